#include "cdmp/smoothing.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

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

// The linear smoother of local polynomial regression: the smoothed value at t_j is
// sum_{k=lo}^{hi} row(k - lo) y_k. Fills lo, hi and row (resized as needed).
void smoother_row(const Eigen::VectorXd& ts, Eigen::Index j, const SmoothingOptions& options,
                  Eigen::Index& lo, Eigen::Index& hi, Eigen::VectorXd& row) {
  const Eigen::Index count = ts.size();
  const double sigma = options.bandwidth_s;
  const double reach = kWindowSigmas * sigma;
  lo = j;
  hi = j;
  while (lo > 0 && ts(j) - ts(lo - 1) <= reach) --lo;
  while (hi + 1 < count && ts(hi + 1) - ts(j) <= reach) ++hi;
  // A window with too few samples for the polynomial takes in the nearest ones.
  const Eigen::Index needed = std::min<Eigen::Index>(options.degree + 1, count);
  while (hi - lo + 1 < needed) {
    const bool left = lo > 0 && (hi + 1 >= count || ts(j) - ts(lo - 1) <= ts(hi + 1) - ts(j));
    if (left) {
      --lo;
    } else {
      ++hi;
    }
  }
  const int terms = static_cast<int>(std::min<Eigen::Index>(options.degree + 1, hi - lo + 1));
  const double edge_weight = std::exp(-0.5 * kWindowSigmas * kWindowSigmas);
  row.resize(hi - lo + 1);
  Gram gram = Gram::Zero(terms, terms);
  Moments powers(terms);
  for (Eigen::Index k = lo; k <= hi; ++k) {
    const double u = (ts(k) - ts(j)) / sigma;  // scaled time keeps the Gram matrix well scaled
    // Samples taken in beyond the window weigh like its edge, not (almost) nothing.
    const double weight = std::max(std::exp(-0.5 * u * u), edge_weight);
    powers(0) = 1.0;
    for (int d = 1; d < terms; ++d) powers(d) = powers(d - 1) * u;
    gram.noalias() += weight * powers * powers.transpose();
    row(k - lo) = weight;
  }
  // Value at u = 0 is the constant coefficient: e_0^T G^-1 B^T W y.
  Moments e0 = Moments::Zero(terms);
  e0(0) = 1.0;
  const Moments a = gram.ldlt().solve(e0);
  for (Eigen::Index k = lo; k <= hi; ++k) {
    const double u = (ts(k) - ts(j)) / sigma;
    double value = 0.0;
    double power = 1.0;
    for (int d = 0; d < terms; ++d) {
      value += a(d) * power;
      power *= u;
    }
    row(k - lo) *= value;
  }
}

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
  Eigen::VectorXd row;
  Eigen::Index lo = 0;
  Eigen::Index hi = 0;
  for (Eigen::Index j = 0; j < count; ++j) {
    smoother_row(ts, j, options, lo, hi, row);
    out.row(j) = row.transpose() * ps.middleRows(lo, hi - lo + 1);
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
  Eigen::VectorXd row;
  Eigen::Index lo = 0;
  Eigen::Index hi = 0;
  for (Eigen::Index j = 0; j < count; ++j) {
    smoother_row(ts, j, options, lo, hi, row);
    const Quat q_j_inv = qconj(qs[j]);
    Eigen::Vector3d r_hat = Eigen::Vector3d::Zero();
    for (Eigen::Index k = lo; k <= hi; ++k) {
      // Full-angle rotation vector of q_k in the chart at q_j (shorter way).
      r_hat += row(k - lo) * rotation_vector(qmul(qs[k], q_j_inv));
    }
    out[j] = qmul(from_rotation_vector(r_hat), qs[j]);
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
