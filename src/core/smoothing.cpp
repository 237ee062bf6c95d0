#include "cdmp/smoothing.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cdmp/error.hpp"

namespace cdmp {

namespace {

// The window reaches 3 sigma either side: the Gaussian weight there is exp(-4.5) = 1.1 %, and
// what lies beyond would change the result by less than that share.
constexpr double kWindowSigmas = 3.0;
constexpr int kMaxDegree = 4;

using Gram =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDegree + 1, kMaxDegree + 1>;
using Moments = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDegree + 1, 1>;

void check_options(const SmoothingOptions& options) {
  if (!(options.bandwidth_s > 0.0) || !std::isfinite(options.bandwidth_s)) {
    throw UsageError("smoothing bandwidth must be a finite number of seconds > 0, got " +
                     std::to_string(options.bandwidth_s));
  }
  if (options.degree < 0 || options.degree > kMaxDegree) {
    throw UsageError("smoothing degree must be 0.." + std::to_string(kMaxDegree) + ", got " +
                     std::to_string(options.degree));
  }
}

void check_sizes(const Eigen::VectorXd& ts, Eigen::Index rows) {
  if (ts.size() != rows) {
    throw DataError("", "smoothing: " + std::to_string(ts.size()) + " time stamps but " +
                            std::to_string(rows) + " samples");
  }
  if (rows < 2) throw DataError("", "smoothing needs at least 2 samples");
}

// A sample this far beyond 3 sigma (relative) still counts as inside the window, so that a
// sample exactly at the edge of an evenly spaced grid (0.15 s at 1 kHz) is in or out for every
// sample alike, whichever way its time stamps round.
constexpr double kReachTolerance = 1e-9;
// A grid whose time stamps all lie within this share of sigma of t_0 + j (t_T - t_0) / (T - 1)
// is evenly spaced: its interior samples share one smoother row (computed on the exact grid),
// which changes a smoothed value by less than this share of the signal's change over a window.
constexpr double kEvenGridTolerance = 1e-10;

// The rows of the linear smoother of local polynomial regression: the smoothed value at t_j is
// sum_{k=lo}^{hi} row(k - lo) y_k. On an evenly spaced grid, every interior sample (its window
// [j - h, j + h]) has the same row, computed once; the others get their own.
class Smoother {
 public:
  Smoother(const Eigen::VectorXd& ts, const SmoothingOptions& options)
      : ts_(ts),
        sigma_(options.bandwidth_s),
        reach_(kWindowSigmas * options.bandwidth_s * (1.0 + kReachTolerance)),
        degree_(options.degree) {
    const Eigen::Index count = ts.size();
    const double step = (ts(count - 1) - ts(0)) / static_cast<double>(count - 1);
    bool even = true;
    for (Eigen::Index j = 0; j < count && even; ++j) {
      even =
          std::abs(ts(j) - (ts(0) + static_cast<double>(j) * step)) <= kEvenGridTolerance * sigma_;
    }
    if (!even) return;
    half_ = static_cast<Eigen::Index>(std::floor(reach_ / step));
    if (2 * half_ + 1 < degree_ + 1 || 2 * half_ + 1 > count) {
      half_ = -1;  // no sample has a full window without widening
      return;
    }
    offsets_.resize(2 * half_ + 1);
    for (Eigen::Index d = -half_; d <= half_; ++d) {
      offsets_(d + half_) = static_cast<double>(d) * step / sigma_;
    }
    shared_.resize(2 * half_ + 1);
    weights(offsets_, shared_);
  }

  // Half width of the shared row (-1 when there is none).
  Eigen::Index half() const { return half_; }
  const double* shared_row() const { return shared_.data(); }

  // True when sample j's window is [j - h, j + h] and its row the shared one.
  bool interior(Eigen::Index j) const {
    const Eigen::Index count = ts_.size();
    if (half_ < 0 || j < half_ || j + half_ >= count) return false;
    const double t = ts_(j);
    return t - ts_(j - half_) <= reach_ && ts_(j + half_) - t <= reach_ &&
           (j == half_ || t - ts_(j - half_ - 1) > reach_) &&
           (j + half_ + 1 == count || ts_(j + half_ + 1) - t > reach_);
  }

  // Sample j's window [lo, hi] and row (the shared one, or one valid until the next call).
  const double* row(Eigen::Index j, Eigen::Index& lo, Eigen::Index& hi) {
    if (interior(j)) {
      lo = j - half_;
      hi = j + half_;
      return shared_.data();
    }
    window(j, lo, hi);
    offsets_.resize(hi - lo + 1);
    for (Eigen::Index k = lo; k <= hi; ++k) offsets_(k - lo) = (ts_(k) - ts_(j)) / sigma_;
    own_.resize(hi - lo + 1);
    weights(offsets_, own_);
    return own_.data();
  }

 private:
  // The samples within reach of t_j; a window with too few samples for the polynomial takes in
  // the nearest ones.
  void window(Eigen::Index j, Eigen::Index& lo, Eigen::Index& hi) const {
    const Eigen::Index count = ts_.size();
    lo = j;
    hi = j;
    while (lo > 0 && ts_(j) - ts_(lo - 1) <= reach_) --lo;
    while (hi + 1 < count && ts_(hi + 1) - ts_(j) <= reach_) ++hi;
    const Eigen::Index needed = std::min<Eigen::Index>(degree_ + 1, count);
    while (hi - lo + 1 < needed) {
      const bool left = lo > 0 && (hi + 1 >= count || ts_(j) - ts_(lo - 1) <= ts_(hi + 1) - ts_(j));
      if (left) {
        --lo;
      } else {
        ++hi;
      }
    }
  }

  // The row for samples at scaled times u (t_k - t_j) / sigma: weighted least squares of the
  // polynomial, whose value at u = 0 is the constant coefficient, e_0^T G^-1 B^T W.
  void weights(const Eigen::VectorXd& u, Eigen::VectorXd& row) const {
    const Eigen::Index size = u.size();
    const int terms = static_cast<int>(std::min<Eigen::Index>(degree_ + 1, size));
    const double edge_weight = std::exp(-0.5 * kWindowSigmas * kWindowSigmas);
    Gram gram = Gram::Zero(terms, terms);
    Moments powers(terms);
    for (Eigen::Index k = 0; k < size; ++k) {
      // Samples taken in beyond the window weigh like its edge, not (almost) nothing.
      const double weight = std::max(std::exp(-0.5 * u(k) * u(k)), edge_weight);
      powers(0) = 1.0;
      for (int d = 1; d < terms; ++d) powers(d) = powers(d - 1) * u(k);
      gram.noalias() += weight * powers * powers.transpose();
      row(k) = weight;
    }
    Moments e0 = Moments::Zero(terms);
    e0(0) = 1.0;
    const Moments a = gram.ldlt().solve(e0);
    for (Eigen::Index k = 0; k < size; ++k) {
      double value = 0.0;
      double power = 1.0;
      for (int d = 0; d < terms; ++d) {
        value += a(d) * power;
        power *= u(k);
      }
      row(k) *= value;
    }
  }

  const Eigen::VectorXd& ts_;
  double sigma_;
  double reach_;
  int degree_;
  Eigen::Index half_ = -1;
  Eigen::VectorXd shared_;   // (2h + 1) the interior row of an even grid
  Eigen::VectorXd own_;      // the row of the last non-interior sample
  Eigen::VectorXd offsets_;  // scratch: scaled times of a window
};

// Fades from 1 at s = 0 to 0 at s >= 1 with zero slope at both ends (C2 at s = 1).
double fade(double s) {
  if (s >= 1.0) return 0.0;
  const double m = 1.0 - s;
  return m * m * m * (1.0 + 3.0 * s);
}

}  // namespace

MatrixX3 smooth_positions(const Eigen::VectorXd& ts, const MatrixX3& ps,
                          const SmoothingOptions& options) {
  if (!options.enabled) return ps;
  check_options(options);
  check_sizes(ts, ps.rows());
  const Eigen::Index count = ts.size();
  MatrixX3 out(count, 3);
  Smoother smoother(ts, options);
  Eigen::Index lo = 0;
  Eigen::Index hi = 0;
  for (Eigen::Index j = 0; j < count; ++j) {
    const double* row = smoother.row(j, lo, hi);
    double sum[3] = {0.0, 0.0, 0.0};
    for (Eigen::Index k = lo; k <= hi; ++k) {
      for (int c = 0; c < 3; ++c) sum[c] += row[k - lo] * ps(k, c);
    }
    out.row(j) << sum[0], sum[1], sum[2];
  }
  // Keep the ends: solve a + b f = d_start, a f + b = d_end with f the fades' overlap.
  const double reach = kWindowSigmas * options.bandwidth_s;
  const double t0 = ts(0);
  const double t1 = ts(count - 1);
  const double f = fade((t1 - t0) / reach);
  const Eigen::RowVector3d d_start = ps.row(0) - out.row(0);
  const Eigen::RowVector3d d_end = ps.row(count - 1) - out.row(count - 1);
  const Eigen::RowVector3d a = (d_start - f * d_end) / (1.0 - f * f);
  const Eigen::RowVector3d b = (d_end - f * d_start) / (1.0 - f * f);
  for (Eigen::Index j = 0; j < count; ++j) {
    out.row(j) += a * fade((ts(j) - t0) / reach) + b * fade((t1 - ts(j)) / reach);
  }
  out.row(0) = ps.row(0);
  out.row(count - 1) = ps.row(count - 1);
  return out;
}

std::vector<Quat> smooth_orientations(const Eigen::VectorXd& ts, const std::vector<Quat>& qs,
                                      const SmoothingOptions& options) {
  if (!options.enabled) return qs;
  check_options(options);
  const auto count = static_cast<Eigen::Index>(qs.size());
  check_sizes(ts, count);
  std::vector<Quat> out(qs.size());
  Smoother smoother(ts, options);
  const Eigen::Index h = smoother.half();
  const double* shared = smoother.shared_row();
  // r_hat_j = sum_k row_j(k) r_kj with r_kj the full-angle rotation vector of q_k in the chart
  // at q_j (shorter way), and r_jk = -r_kj: for two interior samples of an even grid (both with
  // the shared row) one log serves both sums. (q_k * conj(q_j) is not normalized: the log does
  // not depend on the norm.)
  std::vector<Eigen::Vector3d> r_hat(qs.size(), Eigen::Vector3d::Zero());
  std::vector<char> interior(qs.size());
  for (Eigen::Index j = 0; j < count; ++j) interior[j] = smoother.interior(j);
  Eigen::Index lo = 0;
  Eigen::Index hi = 0;
  for (Eigen::Index j = 0; j < count; ++j) {
    const double* row = smoother.row(j, lo, hi);
    const Quat q_j_inv = qconj(qs[j]);
    for (Eigen::Index k = lo; k <= hi; ++k) {
      if (k == j) continue;  // r_jj = 0
      const bool pair = interior[j] && interior[k];
      if (pair && k < j) continue;  // added when q_k was the chart
      const Eigen::Vector3d r = rotation_vector(qs[k] * q_j_inv);
      r_hat[j] += row[k - lo] * r;
      if (pair) r_hat[k] -= shared[j - k + h] * r;
    }
  }
  for (Eigen::Index j = 0; j < count; ++j) {
    out[j] = qmul(from_rotation_vector(r_hat[j]), qs[j]);
  }
  // Keep the ends, as for positions, with the corrections as world-frame rotation vectors.
  const double reach = kWindowSigmas * options.bandwidth_s;
  const double t0 = ts(0);
  const double t1 = ts(count - 1);
  const double f = fade((t1 - t0) / reach);
  const Eigen::Vector3d d_start = rotation_vector(qmul(qs.front(), qconj(out.front())));
  const Eigen::Vector3d d_end = rotation_vector(qmul(qs.back(), qconj(out.back())));
  const Eigen::Vector3d a = (d_start - f * d_end) / (1.0 - f * f);
  const Eigen::Vector3d b = (d_end - f * d_start) / (1.0 - f * f);
  for (Eigen::Index j = 0; j < count; ++j) {
    const Eigen::Vector3d r = a * fade((ts(j) - t0) / reach) + b * fade((t1 - ts(j)) / reach);
    out[j] = qmul(from_rotation_vector(r), out[j]);
  }
  out.front() = qs.front();
  out.back() = qs.back();
  return out;
}

Trajectory smooth_poses(const Trajectory& traj, const SmoothingOptions& options) {
  Trajectory out;
  out.name = traj.name;
  out.query = traj.query;
  out.ts = traj.ts;
  out.ps = smooth_positions(traj.ts, traj.ps, options);
  out.qs = smooth_orientations(traj.ts, traj.qs, options);
  return out;
}

}  // namespace cdmp
