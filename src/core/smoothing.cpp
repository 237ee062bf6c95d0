#include "cdmp/smoothing.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "correlate.hpp"

namespace cdmp {

namespace {

// The window reaches 3 sigma either side, the support of the triweight kernel whose standard
// deviation is sigma (Smoother::weights).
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
    if (!evenly_spaced(ts)) return;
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
    local_regression_row(u, degree_, row);
  }

 public:
  // The row of local polynomial regression of `degree` for samples at scaled times u (weights).
  static void local_regression_row(const Eigen::VectorXd& u, int degree, Eigen::VectorXd& row) {
    const Eigen::Index size = u.size();
    const int terms = static_cast<int>(std::min<Eigen::Index>(degree + 1, size));
    // The triweight kernel (1 - (u / 3)^2)^3 on |u| <= 3, whose standard deviation is 1 (in
    // units of sigma) like the Gaussian's it replaced: it falls to zero at the window's edge with
    // zero slope, so a sample entering or leaving the window as it slides changes the smoothed
    // curve smoothly (a truncated Gaussian made it jump by 1 % of that sample's value, which the
    // difference stencils turned into velocity noise).
    const double edge_weight = 1e-2;
    const auto us = u.array();
    auto weights = row.array();
    // Samples taken in beyond the window weigh like its edge, not (almost) nothing.
    weights =
        (us.abs() <= kWindowSigmas * (1.0 + kReachTolerance))
            .select(
                (1.0 - us.square() / (kWindowSigmas * kWindowSigmas)).max(0.0).cube().max(1e-12),
                edge_weight);
    // The Gram matrix of the weighted powers is a Hankel matrix of the moments
    // sum_k w_k u_k^m, m = 0 .. 2 degree: one vectorized sum per moment.
    const int orders = 2 * terms - 1;
    double moments[2 * kMaxDegree + 1];
    // Reused by every row of the thread: no allocation once it has the largest window's size.
    thread_local Eigen::ArrayXd scratch;
    scratch = weights;
    for (int m = 0; m < orders; ++m) {
      moments[m] = scratch.sum();
      if (m + 1 < orders) scratch *= us;
    }
    Gram gram(terms, terms);
    for (int a = 0; a < terms; ++a) {
      for (int b = 0; b < terms; ++b) gram(a, b) = moments[a + b];
    }
    Moments e0 = Moments::Zero(terms);
    e0(0) = 1.0;
    const Moments a = gram.ldlt().solve(e0);
    // The fitted polynomial's value at each u by Horner's rule, times the sample's weight.
    scratch.setConstant(a(terms - 1));
    for (int d = terms - 2; d >= 0; --d) scratch = scratch * us + a(d);
    weights *= scratch;
  }

 private:
  const Eigen::VectorXd& ts_;
  double sigma_;
  double reach_;
  int degree_;
  Eigen::Index half_ = -1;
  Eigen::VectorXd shared_;   // (2h + 1) the interior row of an even grid
  Eigen::VectorXd own_;      // the row of the last non-interior sample
  Eigen::VectorXd offsets_;  // scratch: scaled times of a window
};

// The smoothed values at the samples first..last of `source` (rows j - first of out): each run
// of interior samples by sliding the shared row over the run's windows (detail::correlate, the
// same sums as row by row), the other samples row by row. `cover(lo, hi)` is called before rows
// lo..hi of source are read; `diagonal` (if given) gets the sum of each row's own weight.
template <class Cover>
void smooth_range(Smoother& smoother, const MatrixX3& source, Eigen::Index first, Eigen::Index last,
                  MatrixX3& out, double* diagonal, Cover&& cover) {
  const Eigen::Index h = smoother.half();
  Eigen::Index lo = 0;
  Eigen::Index hi = 0;
  for (Eigen::Index j = first; j <= last;) {
    if (smoother.interior(j)) {
      Eigen::Index end = j;
      while (end < last && smoother.interior(end + 1)) ++end;
      cover(j - h, end + h);
      for (int c = 0; c < 3; ++c) {
        detail::correlate(smoother.shared_row(), 2 * h + 1, source.col(c).data() + (j - h),
                          end - j + 1, out.col(c).data() + (j - first));
      }
      for (; j <= end; ++j) {
        if (diagonal != nullptr) *diagonal += smoother.shared_row()[h];
      }
      continue;
    }
    const double* row = smoother.row(j, lo, hi);
    cover(lo, hi);
    if (diagonal != nullptr) *diagonal += row[j - lo];
    const Eigen::Map<const Eigen::VectorXd> weights(row, hi - lo + 1);
    for (int c = 0; c < 3; ++c) {
      out(j - first, c) = weights.dot(source.col(c).segment(lo, hi - lo + 1));
    }
    ++j;
  }
}

// Fades from 1 at s = 0 to 0 at s >= 1, (1 - s^2)^3: C2 at s = 1, and even in s, so that every
// odd derivative is zero at s = 0: a correction by it adds no velocity at the end it keeps, not
// even to the one-sided difference stencils (cdmp/differentiate.hpp), exact to O(dt^3).
double fade(double s) {
  if (s >= 1.0) return 0.0;
  const double m = 1.0 - s * s;
  return m * m * m;
}

// The order of the differences of the noise estimate: a polynomial of degree < 4 (the local
// shape of a smooth movement over 5 samples) has none, white noise all of its variance.
constexpr Eigen::Index kNoiseOrder = 4;

// The samples beyond each end that the reflection adds: those within reach of it, at most
// count - 1.
Eigen::Index reflected_count(const Eigen::VectorXd& ts, double reach) {
  const Eigen::Index count = ts.size();
  Eigen::Index m = 0;
  while (m + 1 < count && ts(m + 1) - ts(0) <= reach && ts(count - 1) - ts(count - 2 - m) <= reach)
    ++m;
  return m;
}

// How many samples are mirrored beyond the start and beyond the end: m (reflected_count) at an
// end at rest, none at a moving one.
struct Mirror {
  Eigen::Index before = 0;
  Eigen::Index after = 0;
};

// The time stamps with the samples of `mirror` reflected about the ends: t_{-k} = 2 t_0 - t_k.
Eigen::VectorXd reflected_times(const Eigen::VectorXd& ts, const Mirror& mirror) {
  const Eigen::Index count = ts.size();
  Eigen::VectorXd out(count + mirror.before + mirror.after);
  for (Eigen::Index k = 1; k <= mirror.before; ++k) out(mirror.before - k) = 2.0 * ts(0) - ts(k);
  for (Eigen::Index k = 1; k <= mirror.after; ++k) {
    out(mirror.before + count - 1 + k) = 2.0 * ts(count - 1) - ts(count - 1 - k);
  }
  out.segment(mirror.before, count) = ts;
  return out;
}

// The largest range of the axes of ys, max_c (max_k y_kc - min_k y_kc).
double range_of(const MatrixX3& ys) {
  return (ys.colwise().maxCoeff() - ys.colwise().minCoeff()).maxCoeff();
}

// Whether one end (`first` true: the start) is at rest: the slope at the end of the cubic
// fitted by least squares to the samples within `reach` (and 5 % of the duration) of it (at
// least 5) is within 3 standard
// errors of zero for white noise of standard deviation `noise` per axis (its norm against
// 3 sqrt(3) times the standard error of one axis).
bool at_rest(const Eigen::VectorXd& ts, const MatrixX3& ys, bool first, double reach, double noise,
             double range) {
  const Eigen::Index count = ts.size();
  const double duration = ts(count - 1) - ts(0);
  // The test looks at most 5 % of the movement into it: further in, a movement that starts at
  // rest has already gathered speed, and a quadratic would call it moving.
  const Eigen::Index size = std::min(
      count, std::max<Eigen::Index>(reflected_count(ts, std::min(reach, 0.05 * duration)) + 1, 5));
  const Eigen::Index lo = first ? 0 : count - size;
  const double t_end = first ? ts(0) : ts(count - 1);
  // A cubic, so that the slope of a start at rest with a constant jerk (a minimum-jerk start) is
  // estimated without bias: its normal equations from the moments sum_k s_k^m (m = 0..6) and
  // sum_k s_k^m y_k (m = 0..3), s_k = t_k - t_end, in fixed-size sums (no design matrix).
  double moments[7] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  Eigen::Matrix<double, 4, 3> rhs = Eigen::Matrix<double, 4, 3>::Zero();
  for (Eigen::Index k = 0; k < size; ++k) {
    const double s = ts(lo + k) - t_end;
    double power = 1.0;
    for (int m = 0; m < 7; ++m) {
      moments[m] += power;
      if (m < 4) rhs.row(m) += power * ys.row(lo + k);
      power *= s;
    }
  }
  Eigen::Matrix4d gram;
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) gram(a, b) = moments[a + b];
  }
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(gram);
  if (ldlt.info() != Eigen::Success) return false;
  // Column 1 of the inverse: its entry 1 is the slope's variance per unit noise variance, and
  // (gram symmetric) its transpose times rhs the fitted slope of each axis.
  const Eigen::Vector4d column = ldlt.solve(Eigen::Vector4d::UnitY());
  if (!(column(1) > 0.0) || !std::isfinite(column(1))) return false;
  const Eigen::RowVector3d slope = column.transpose() * rhs;
  // Within 3 standard errors of zero, or below 1 % of the movement's mean speed (its largest
  // range over the duration, range_of), what is left of a start at rest in a clean recording.
  return slope.norm() <=
         3.0 * std::sqrt(3.0) * noise * std::sqrt(column(1)) + 0.01 * range / duration;
}

// Samples mirrored as `mirror` says, y_{-k} = y_k: the smoothed curve has zero slope at an end
// at rest. (A moving end keeps its one-sided windows, which reproduce a polynomial of the
// smoothing's degree exactly.) The orientations are not copied: sample k of the extension is
// the recorded sample it mirrors.
class MirroredOrientations {
 public:
  MirroredOrientations(const std::vector<Quat>& qs, const Mirror& mirror)
      : qs_(qs), count_(static_cast<Eigen::Index>(qs.size())), mirror_(mirror) {}

  Eigen::Index size() const { return count_ + mirror_.before + mirror_.after; }
  const Quat& operator[](Eigen::Index k) const {
    const Eigen::Index j = k - mirror_.before;  // q_{-j} = q_j, q_{T-1+j} = q_{T-1-j}
    return qs_[static_cast<std::size_t>(j < 0 ? -j : (j < count_ ? j : 2 * (count_ - 1) - j))];
  }

 private:
  const std::vector<Quat>& qs_;
  Eigen::Index count_;
  Mirror mirror_;
};

MatrixX3 mirrored_positions(const MatrixX3& ps, const Mirror& mirror) {
  const Eigen::Index count = ps.rows();
  MatrixX3 out(count + mirror.before + mirror.after, 3);
  for (Eigen::Index k = 1; k <= mirror.before; ++k) out.row(mirror.before - k) = ps.row(k);
  for (Eigen::Index k = 1; k <= mirror.after; ++k) {
    out.row(mirror.before + count - 1 + k) = ps.row(count - 1 - k);
  }
  out.middleRows(mirror.before, count) = ps;
  return out;
}

// The orientations as a curve in R^3 for the noise estimate and the rest test: the sum of the
// world-frame rotation vectors of the steps, u_j = sum_{i <= j} 2 qlog_short(q_i * conj(q_{i-1})),
// which moves like the orientation (and equals its rotation vector for a rotation about a fixed
// axis).
MatrixX3 orientation_curve(const std::vector<Quat>& qs) {
  MatrixX3 out(static_cast<Eigen::Index>(qs.size()), 3);
  out.row(0).setZero();
  for (std::size_t j = 1; j < qs.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    out.row(i) = out.row(i - 1) + rotation_vector(qmul(qs[j], qconj(qs[j - 1]))).transpose();
  }
  return out;
}

// Positions smoothed at sigma with the ends reflected; `trace` gets the sum of the weights each
// smoothed sample gives its own recorded value (the trace of the linear smoother, mirrors aside).
// Which ends of a recording are at rest (at_rest) for smoothing at sigma.
struct Ends {
  bool rest_start = false;
  bool rest_end = false;
};

// `range` is range_of(ys), given by a caller that tests many sigmas.
Ends ends_of(const Eigen::VectorXd& ts, const MatrixX3& ys, double sigma, double noise,
             double range) {
  const double reach = kWindowSigmas * sigma;
  return Ends{at_rest(ts, ys, true, reach, noise, range),
              at_rest(ts, ys, false, reach, noise, range)};
}

Ends ends_of(const Eigen::VectorXd& ts, const MatrixX3& ys, double sigma, double noise) {
  return ends_of(ts, ys, sigma, noise, range_of(ys));
}

Mirror mirror_of(const Eigen::VectorXd& ts, double sigma, const Ends& ends) {
  const Eigen::Index m = reflected_count(ts, kWindowSigmas * sigma * (1.0 + kReachTolerance));
  return Mirror{ends.rest_start ? m : 0, ends.rest_end ? m : 0};
}

MatrixX3 smooth_reflected(const Eigen::VectorXd& ts, const MatrixX3& ps, double sigma, int degree,
                          const Ends& ends, double* trace) {
  const Eigen::Index count = ts.size();
  const Mirror mirror = mirror_of(ts, sigma, ends);
  const Eigen::Index m = mirror.before;
  const Eigen::VectorXd ext_ts = reflected_times(ts, mirror);
  const MatrixX3 ext = mirrored_positions(ps, mirror);
  MatrixX3 out(count, 3);
  Smoother smoother(ext_ts, SmoothingOptions{true, false, sigma, degree});
  double diagonal = 0.0;
  smooth_range(smoother, ext, m, m + count - 1, out, &diagonal, [](Eigen::Index, Eigen::Index) {});
  if (trace != nullptr) *trace = diagonal;
  return out;
}

// Moves the first and last samples of `out` back onto the recorded ones (d_start, d_end: what
// is missing there) by corrections a fade(s_start) + b fade(s_end) that fade out over `reach`,
// with a + b f = d_start, a f + b = d_end, f the fades' overlap.
template <class Apply>
void keep_ends(const Eigen::VectorXd& ts, double reach, const Eigen::Vector3d& d_start,
               const Eigen::Vector3d& d_end, Apply&& apply) {
  const Eigen::Index count = ts.size();
  const double t0 = ts(0);
  const double t1 = ts(count - 1);
  const double f = fade((t1 - t0) / reach);
  const Eigen::Vector3d a = (d_start - f * d_end) / (1.0 - f * f);
  const Eigen::Vector3d b = (d_end - f * d_start) / (1.0 - f * f);
  if (a.isZero(0.0) && b.isZero(0.0)) return;  // both ends at rest: nothing to correct
  for (Eigen::Index j = 0; j < count; ++j) {
    const double fa = fade((ts(j) - t0) / reach);
    const double fb = fade((t1 - ts(j)) / reach);
    if (fa == 0.0 && fb == 0.0) continue;  // beyond reach of both ends
    apply(j, Eigen::Vector3d(a * fa + b * fb));
  }
}

// The farthest the window of a bandwidth that choose_bandwidth tries on an uneven grid reaches,
// in median steps (candidate_bandwidths). A recording with a clock's jitter of 30 s at 1 kHz,
// whose C_p minimum is at sigma = 4 s (a window of 24000 samples), took 196 s to fit without it.
constexpr double kUnevenReach = 200.0;

// The candidates of choose_bandwidth: sigma_0 = half the median step (a window of one sample
// each side), times sqrt(2) up to a sixth of the duration (a window of half of it).
std::vector<double> candidate_bandwidths(const Eigen::VectorXd& ts) {
  const Eigen::Index count = ts.size();
  std::vector<double> steps(static_cast<std::size_t>(count - 1));
  for (Eigen::Index j = 1; j < count; ++j)
    steps[static_cast<std::size_t>(j - 1)] = ts(j) - ts(j - 1);
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  const double median = steps[steps.size() / 2];
  double longest = (ts(count - 1) - ts(0)) / 6.0;
  // On an uneven grid every sample has a row of its own, over the samples within 3 sigma: the
  // candidates stop where that window reaches kUnevenReach median steps either side, so that
  // the choice and the smoothing cost O(T kUnevenReach) instead of O(T^2).
  if (!evenly_spaced(ts)) longest = std::min(longest, kUnevenReach * median / kWindowSigmas);
  std::vector<double> out;
  for (double sigma = 0.5 * median; sigma <= longest; sigma *= std::sqrt(2.0)) out.push_back(sigma);
  return out;
}

// The smoothed orientations of ext[m .. m + count) in the chart of each sample: q_hat_j =
// exp(r_hat_j) q_j, r_hat_j = sum_k row_j(k) r_kj with r_kj the full-angle rotation vector of
// q_k in the chart at q_j (shorter way), and r_jk = -r_kj: for two interior samples of an even
// grid (both with the shared row, both smoothed) one log serves both sums. (q_k * conj(q_j) is
// not normalized: the log does not depend on the norm.) One log per pair of samples in a window.
std::vector<Quat> smooth_in_own_charts(const MirroredOrientations& ext, Smoother& smoother,
                                       Eigen::Index m, Eigen::Index count) {
  const Eigen::Index h = smoother.half();
  const double* shared = smoother.shared_row();
  const Eigen::Index total = ext.size();
  std::vector<Eigen::Vector3d> r_hat(static_cast<std::size_t>(total), Eigen::Vector3d::Zero());
  std::vector<char> interior(static_cast<std::size_t>(total));
  for (Eigen::Index j = 0; j < total; ++j) {
    interior[j] = j >= m && j < m + count && smoother.interior(j);
  }
  Eigen::Index lo = 0;
  Eigen::Index hi = 0;
  for (Eigen::Index j = m; j < m + count; ++j) {
    const double* row = smoother.row(j, lo, hi);
    const Quat q_j_inv = qconj(ext[j]);
    for (Eigen::Index k = lo; k <= hi; ++k) {
      if (k == j) continue;  // r_jj = 0
      const bool pair = interior[j] && interior[k];
      if (pair && k < j) continue;  // added when q_k was the chart
      const Eigen::Vector3d r = rotation_vector(ext[k] * q_j_inv);
      r_hat[j] += row[k - lo] * r;
      if (pair) r_hat[k] -= shared[j - k + h] * r;
    }
  }
  std::vector<Quat> out(static_cast<std::size_t>(count));
  for (Eigen::Index j = 0; j < count; ++j) {
    out[j] = qmul(from_rotation_vector(r_hat[m + j]), ext[m + j]);
  }
  return out;
}

// The smoother applied to orientations in the chart at one sample q_c: the rotation vectors
// a_k = 2 qlog_short(q_k * conj(q_c)) of the samples in the windows (each log once per chart),
// smoothed as positions are, r_hat_j = sum_k row_j(k) a_k, q_hat_j = exp(r_hat_j) q_c.
class ChartSmoother {
 public:
  ChartSmoother(const MirroredOrientations& ext, Smoother& smoother)
      : ext_(ext), smoother_(smoother), coords_(ext.size(), 3) {}

  // r_hat_j (rows j - first of out) for the samples first..last in the chart at ext[centre].
  void smooth(Eigen::Index centre, Eigen::Index first, Eigen::Index last, MatrixX3& out) {
    centre_inv_ = qconj(ext_[centre]);
    have_lo_ = 1;
    have_hi_ = 0;
    out.resize(last - first + 1, 3);
    smooth_range(smoother_, coords_, first, last, out, nullptr,
                 [this](Eigen::Index lo, Eigen::Index hi) { cover(lo, hi); });
    correct(first, last, out);
  }

 private:
  // Adds to r_hat_j (rows j - first of out) the third-order term by which the chart at c
  // differs from the chart at q_j (smooth_in_block_charts): E_j = (tr(C_j) I - C_j) a_j / 12,
  // C_j = sum_k w_jk a_k a_k^T - abar_j abar_j^T the spread of the window about its weighted
  // mean abar_j = r_hat_j. C_j, a window sum that changes over h samples, is computed at knots
  // about h / 12 samples apart and between them interpolated by cubic Hermite segments with
  // the knots' central-difference slopes (continuous in value and slope, so that the
  // correction adds no kinks for the difference stencils to turn into spikes of the
  // acceleration).
  void correct(Eigen::Index first, Eigen::Index last, MatrixX3& out) {
    const auto apply = [&](Eigen::Index j, const Eigen::Matrix3d& c) {
      const Eigen::Vector3d a = coords_.row(j).transpose();
      out.row(j - first) += ((c.trace() * a - c * a) / 12.0).transpose();
    };
    if (first == last) {
      apply(first, spread(first, out.row(0)));
      return;
    }
    const Eigen::Index step = std::max<Eigen::Index>(smoother_.half() / 12, 1);
    const Eigen::Index n = (last - first + step - 1) / step;
    knots_.resize(static_cast<std::size_t>(n + 1));
    spreads_.resize(static_cast<std::size_t>(n + 1));
    for (Eigen::Index i = 0; i <= n; ++i) {
      knots_[i] = first + (i * (last - first) + n / 2) / n;
      spreads_[i] = spread(knots_[i], out.row(knots_[i] - first));
    }
    // The slope at knot i per sample, by central differences (one-sided at the ends).
    const auto slope = [&](Eigen::Index i) -> Eigen::Matrix3d {
      const Eigen::Index lo = std::max<Eigen::Index>(i - 1, 0);
      const Eigen::Index hi = std::min<Eigen::Index>(i + 1, n);
      return (spreads_[hi] - spreads_[lo]) / static_cast<double>(knots_[hi] - knots_[lo]);
    };
    for (Eigen::Index i = 0; i < n; ++i) {
      const double span = static_cast<double>(knots_[i + 1] - knots_[i]);
      const Eigen::Matrix3d m0 = span * slope(i);
      const Eigen::Matrix3d m1 = span * slope(i + 1);
      const Eigen::Index end = i + 1 < n ? knots_[i + 1] : knots_[i + 1] + 1;
      for (Eigen::Index j = knots_[i]; j < end; ++j) {
        const double t = static_cast<double>(j - knots_[i]) / span;
        const double t2 = t * t;
        const double t3 = t2 * t;
        apply(j, (2.0 * t3 - 3.0 * t2 + 1.0) * spreads_[i] + (t3 - 2.0 * t2 + t) * m0 +
                     (3.0 * t2 - 2.0 * t3) * spreads_[i + 1] + (t3 - t2) * m1);
      }
    }
  }

  // C_j for the window mean abar (row j of the smoothed chart coordinates), by sums over the
  // window of w_k a_ku a_kv.
  Eigen::Matrix3d spread(Eigen::Index j, const Eigen::RowVector3d& abar) {
    Eigen::Index lo = 0;
    Eigen::Index hi = 0;
    const double* row = smoother_.row(j, lo, hi);
    const Eigen::Index size = hi - lo + 1;
    const Eigen::Map<const Eigen::ArrayXd> w(row, size);
    const auto a = coords_.middleRows(lo, size).array();
    Eigen::Matrix3d c;
    for (int u = 0; u < 3; ++u) {
      for (int v = u; v < 3; ++v) {
        c(u, v) = (w * a.col(u) * a.col(v)).sum() - abar(u) * abar(v);
        c(v, u) = c(u, v);
      }
    }
    return c;
  }

  // The chart coordinates of ext[lo..hi] computed (windows slide forward: only the new ones).
  void cover(Eigen::Index lo, Eigen::Index hi) {
    if (have_lo_ > have_hi_) {
      compute(lo, hi);
      have_lo_ = lo;
      have_hi_ = hi;
      return;
    }
    if (lo < have_lo_) compute(lo, have_lo_ - 1);
    if (hi > have_hi_) compute(have_hi_ + 1, hi);
    have_lo_ = std::min(have_lo_, lo);
    have_hi_ = std::max(have_hi_, hi);
  }
  void compute(Eigen::Index from, Eigen::Index to) {
    for (Eigen::Index k = from; k <= to; ++k) {
      coords_.row(k) = rotation_vector(ext_[k] * centre_inv_).transpose();
    }
  }

  const MirroredOrientations& ext_;
  Smoother& smoother_;
  MatrixX3 coords_;  // (ext size x 3) a_k of the current chart, valid on [have_lo_, have_hi_]
  std::vector<Eigen::Index> knots_;       // scratch of correct
  std::vector<Eigen::Matrix3d> spreads_;  // C at knots_
  Quat centre_inv_;
  Eigen::Index have_lo_ = 1;
  Eigen::Index have_hi_ = 0;
};

// The quintic smoothstep 6 s^5 - 15 s^4 + 10 s^3: 0 at s = 0, 1 at s = 1, with zero first and
// second derivatives at both, so that a blend by it adds no jump to the estimated velocities
// and accelerations.
double blend_weight(double s) { return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)); }

// The smoothed orientations of ext[m .. m + count) in one chart per block of at most B = block
// samples: the range is cut into n = ceil(count / B) blocks [b_i, b_{i+1}), b_i = m + floor(i
// count / n), and block i is smoothed in the chart at its middle sample c_i. Across each boundary
// b_i the result passes from the left chart's (x) to the right chart's (y) over the W = max(B / 6,
// 2) samples from t_i = b_i - floor(W / 2): q_hat_j = exp(w 2 qlog_short(y x^-1)) x, w =
// blend_weight((j - t_i) / W); every other sample is in its block's chart alone. Each chart
// takes the logs of the samples its outputs' windows cover (its block, W / 2 and h either side):
// about (1 + (W + 2 h) / B) T logs in all, 1.83 T for B = 3 h, and (1 + W / B) T sums of a
// window (against one log per pair of samples in a window in the chart of each sample,
// smooth_in_own_charts). Each chart's third-order term (below) is added to its results
// (ChartSmoother::correct), so that what is left of the difference from each sample's own chart
// is of fourth order and the charts' results agree where they meet.
//
// What this changes. Let a_k = log(q_k q_c^-1) in the chart at c, b = log(q_j q_c^-1),
// abar = sum_k w_k a_k (sum_k w_k = 1). By the Baker-Campbell-Hausdorff series (full-angle
// vectors, [A, B] = A x B), log(q_k q_j^-1) = BCH(a_k, -b), and the chart of q_j gives
// exp(sum_k w_k BCH(a_k, -b)) q_j = exp(abar + E) q_c with the first and second order terms of
// the two charts equal and E = -(1/12) sum_k w_k (a_k - abar) x ((a_k - abar) x b) + O(|a|^4):
// |E| <= (1/12) |b| sum_k |w_k| |a_k - abar|^2, second order in the window's angle times the
// angle |b| from the chart's centre (the rotation over at most B / 2 + W / 2 + 1 samples), and
// zero for a rotation about a fixed axis. With (a x (a x b)) = a (a . b) - b |a|^2 and sum_k
// w_k = 1, E = (tr(C) I - C) b / 12, C = sum_k w_k a_k a_k^T - abar abar^T, which correct adds
// (b = a_j, the sample's own chart coordinate). The blend stays within the two charts' results.
std::vector<Quat> smooth_in_block_charts(const MirroredOrientations& ext, Smoother& smoother,
                                         Eigen::Index m, Eigen::Index count, Eigen::Index block) {
  const Eigen::Index blocks = (count + block - 1) / block;
  const Eigen::Index width = std::max<Eigen::Index>(block / 6, 2);
  const auto boundary = [&](Eigen::Index i) { return m + i * count / blocks; };
  ChartSmoother charts(ext, smoother);
  std::vector<Quat> out(static_cast<std::size_t>(count));
  const auto in_chart = [&](const MatrixX3& r, Eigen::Index row, Eigen::Index centre) {
    return qmul(from_rotation_vector(r.row(row).transpose()), ext[centre]);
  };
  MatrixX3 previous;
  MatrixX3 current;
  Eigen::Index previous_first = m;
  Eigen::Index previous_centre = m;
  for (Eigen::Index i = 0; i < blocks; ++i) {
    const Eigen::Index start = boundary(i);
    const Eigen::Index end = boundary(i + 1);  // the block is [start, end)
    const Eigen::Index centre = (start + end - 1) / 2;
    // The outputs of this chart: its block with the transitions either side.
    const Eigen::Index first = i > 0 ? start - width / 2 : start;
    const Eigen::Index last = i + 1 < blocks ? end - width / 2 + width - 1 : end - 1;
    charts.smooth(centre, first, last, current);
    const Eigen::Index alone = i > 0 ? first + width : start;
    const Eigen::Index next = i + 1 < blocks ? end - width / 2 : end;
    for (Eigen::Index j = alone; j < next; ++j) out[j - m] = in_chart(current, j - first, centre);
    for (Eigen::Index j = first; j < alone; ++j) {  // the transition from the previous chart
      const double w = blend_weight(static_cast<double>(j - first) / static_cast<double>(width));
      const Quat x = in_chart(previous, j - previous_first, previous_centre);
      if (w == 0.0) {
        out[j - m] = x;
        continue;
      }
      const Quat y = in_chart(current, j - first, centre);
      out[j - m] = qmul(from_rotation_vector(w * rotation_vector(qmul(y, qconj(x)))), x);
    }
    std::swap(previous, current);
    previous_first = first;
    previous_centre = centre;
  }
  return out;
}

// Mallows' C_p of the smoother at sigma (choose_bandwidth): |y - L y|^2 + 2 noise^2 tr(L) -
// n noise^2 over the three axes, n = 3 T.
//
// When both ends are at rest (mirrored) on an even grid and every sample has the shared row h
// (its half width at most the mirrored count), L y is the circular convolution of h with the
// even periodic extension y~ of period N = 2 (T - 1) (y~_-k = y_k, y~_{T-1+k} = y_{T-1-k}, the
// mirrors of smooth_reflected). Its residual e~ = g (*) y~, g = delta - h, summed over one period
// is sum_l c_l R_l (Parseval), with c the autocorrelation of g (lags |l| <= 2 h) and R the
// circular autocorrelation of y~, computed once per recording by FFT (Eigen's FFT module). One
// period counts e_0 and e_{T-1} once and every other sample twice: |y - L y|^2 = (sum_l c_l R_l
// + e_0^2 + e_{T-1}^2) / 2, with e_0 and e_{T-1} computed directly. The same value as
// smoothing the recording (to rounding; tested), in O(h^2 + h) per candidate instead of
// O(T h). Otherwise the recording is smoothed (smooth_reflected).
// What MallowsCp's periodic extension needs of the smoother at one sigma, the same for every
// curve on the same time stamps (both ends mirrored), so that the position and orientation
// searches (same stamps, same candidates) compute it once: whether it applies (every sample has
// the shared row), the row and c_l = sum_d g_d g_{d+l}, g = delta - row, l = 0..2h.
class PeriodicRows {
 public:
  struct Entry {
    double sigma = 0.0;
    bool usable = false;
    Eigen::VectorXd row;  // (2h + 1) row[d + h], d = -h..h
    Eigen::VectorXd c;    // (2h + 1) c_l
  };

  PeriodicRows(const Eigen::VectorXd& ts, int degree) : ts_(ts), degree_(degree) {}

  const Entry& at(double sigma) {
    for (const Entry& e : entries_) {
      if (e.sigma == sigma) return e;
    }
    entries_.push_back(make(sigma));
    return entries_.back();
  }

 private:
  Entry make(double sigma) {
    Entry out;
    out.sigma = sigma;
    const Eigen::Index count = ts_.size();
    const Mirror mirror = mirror_of(ts_, sigma, Ends{true, true});
    if (!on_grid(sigma, mirror.before, out)) {
      const Eigen::VectorXd ext_ts = reflected_times(ts_, mirror);
      Smoother smoother(ext_ts, SmoothingOptions{true, false, sigma, degree_});
      const Eigen::Index h = smoother.half();
      if (h < 0 || h > mirror.before || h > count - 2) return out;
      for (Eigen::Index j = mirror.before; j < mirror.before + count; ++j) {
        if (!smoother.interior(j)) return out;
      }
      out.usable = true;
      out.row = Eigen::Map<const Eigen::VectorXd>(smoother.shared_row(), 2 * h + 1);
    }
    if (!out.usable) return out;
    const Eigen::Index h = (out.row.size() - 1) / 2;
    // c_l = sum_k g_k g_{k+l}: the correlation of g with itself padded by 2h zeros, in blocks
    // of lags l0.. whose sums stop at k = 2h - l0 (the terms beyond are the padding's zeros).
    Eigen::VectorXd padded = Eigen::VectorXd::Zero(4 * h + 1);
    padded.head(2 * h + 1) = -out.row;
    padded(h) += 1.0;
    out.c.resize(2 * h + 1);
    constexpr Eigen::Index kLagBlock = 32;
    for (Eigen::Index l0 = 0; l0 <= 2 * h; l0 += kLagBlock) {
      detail::correlate(padded.data(), 2 * h + 1 - l0, padded.data() + l0,
                        std::min(kLagBlock, 2 * h + 1 - l0), out.c.data() + l0);
    }
    return out;
  }

  // What the code above finds from the stamps mirrored by m (the Smoother on them and its test
  // of every sample), without building them, where the stamps lie so near their grid that the
  // answer is certain: the stamps' largest deviation from the line t_0 + j step, dev, moves
  // the mirrored stamps' differences from a whole number of their grid's steps by at most
  // 12 dev and the rounding (3 dev for a mirrored stamp, as much again through the step), so
  // with 3 sigma farther than that from both h and h + 1 steps every sample is interior. Sets
  // `out` (usable, row) and returns true where it decides; false where the test must run.
  bool on_grid(double sigma, Eigen::Index m, Entry& out) {
    const Eigen::Index count = ts_.size();
    if (deviation_ < 0.0) {
      const double step = (ts_(count - 1) - ts_(0)) / static_cast<double>(count - 1);
      deviation_ = 0.0;
      for (Eigen::Index j = 0; j < count; ++j) {
        deviation_ =
            std::max(deviation_, std::abs(ts_(j) - (ts_(0) + static_cast<double>(j) * step)));
      }
      // A tenth of evenly_spaced's 1e-6 of a step: the mirrored stamps are then even too.
      near_grid_ = deviation_ <= 1e-7 * step;
    }
    if (!near_grid_) return false;
    // The first and last mirrored stamps and the step, as reflected_times and Smoother form them.
    const Eigen::Index total = count + 2 * m;
    const double first = m > 0 ? 2.0 * ts_(0) - ts_(m) : ts_(0);
    const double last = m > 0 ? 2.0 * ts_(count - 1) - ts_(count - 1 - m) : ts_(count - 1);
    const double step = (last - first) / static_cast<double>(total - 1);
    const double reach = kWindowSigmas * sigma * (1.0 + kReachTolerance);
    const auto h = static_cast<Eigen::Index>(std::floor(reach / step));
    const double scale = 3.0 * std::max(std::abs(ts_(0)), std::abs(ts_(count - 1))) + step;
    const double slack = 12.0 * deviation_ + 64.0 * std::numeric_limits<double>::epsilon() * scale;
    if (!(reach - static_cast<double>(h) * step > slack &&
          static_cast<double>(h + 1) * step - reach > slack)) {
      return false;
    }
    if (2 * h + 1 < degree_ + 1 || 2 * h + 1 > total || h > m || h > count - 2) return true;
    Eigen::VectorXd offsets(2 * h + 1);
    for (Eigen::Index d = -h; d <= h; ++d) {
      offsets(d + h) = static_cast<double>(d) * step / sigma;
    }
    out.row.resize(2 * h + 1);
    Smoother::local_regression_row(offsets, degree_, out.row);
    out.usable = true;
    return true;
  }

  const Eigen::VectorXd& ts_;
  int degree_;
  double deviation_ = -1.0;  // on_grid's dev, -1: not yet computed
  bool near_grid_ = false;
  std::vector<Entry> entries_;  // one per sigma asked for (a score of candidates at most)
};

class MallowsCp {
 public:
  // `rows` (not owned) may be shared by the MallowsCp of other curves on the same ts and degree.
  MallowsCp(const Eigen::VectorXd& ts, const MatrixX3& ys, double noise, int degree,
            PeriodicRows& rows)
      : ts_(ts), ys_(ys), noise_(noise), degree_(degree), range_(range_of(ys)), rows_(rows) {}

  // `periodic` (if given) says whether the periodic extension was used.
  double operator()(double sigma, bool direct, bool* periodic = nullptr) {
    const Ends ends = ends_at(sigma);
    const double n = 3.0 * static_cast<double>(ts_.size());
    const double variance = noise_ * noise_;
    double trace = 0.0;
    double squares = 0.0;
    const bool used =
        !direct && ends.rest_start && ends.rest_end && by_period(sigma, squares, trace);
    if (!used) {
      const MatrixX3 smoothed = smooth_reflected(ts_, ys_, sigma, degree_, ends, &trace);
      squares = (ys_ - smoothed).squaredNorm();
    }
    if (periodic != nullptr) *periodic = used;
    return squares + 2.0 * variance * 3.0 * trace - n * variance;
  }

 private:
  // ends_of at sigma. at_rest sees sigma only through its reach capped at 5 % of the duration,
  // the same for every candidate beyond the cap: the last answer is kept for it.
  Ends ends_at(double sigma) {
    const double duration = ts_(ts_.size() - 1) - ts_(0);
    const double capped = std::min(kWindowSigmas * sigma, 0.05 * duration);
    if (!(capped == ends_reach_)) {
      ends_ = ends_of(ts_, ys_, sigma, noise_, range_);
      ends_reach_ = capped;
    }
    return ends_;
  }

  // |y - L y|^2 and tr(L) by the periodic extension, if it applies at sigma (false: not).
  bool by_period(double sigma, double& squares, double& trace) {
    const Eigen::Index count = ts_.size();
    const PeriodicRows::Entry& entry = rows_.at(sigma);
    if (!entry.usable) return false;
    const Eigen::Index h = (entry.row.size() - 1) / 2;
    if (lags_.size() == 0) autocorrelation();
    const double* row = entry.row.data() + h;  // row[d], d = -h..h
    // P = c_0 R_0 + 2 sum_{l>0} c_l R_l (c: PeriodicRows), as one vectorized dot product (a
    // serial sum waited on each addition's latency).
    const double period = 2.0 * entry.c.dot(lags_.head(2 * h + 1)) - entry.c(0) * lags_(0);
    // e_0 = y_0 - row[0] y_0 - sum_{d>0} row[d] (y_d + y_d), and the mirror image at the end.
    Eigen::RowVector3d e0 = (1.0 - row[0]) * ys_.row(0);
    Eigen::RowVector3d e1 = (1.0 - row[0]) * ys_.row(count - 1);
    for (Eigen::Index d = 1; d <= h; ++d) {
      e0 -= 2.0 * row[d] * ys_.row(d);
      e1 -= 2.0 * row[d] * ys_.row(count - 1 - d);
    }
    squares = 0.5 * (period + e0.squaredNorm() + e1.squaredNorm());
    trace = static_cast<double>(count) * row[0];
    return true;
  }

  // R_l = sum_i y~_i . y~_{i+l} (indices mod N, the three axes summed), l = 0..N-1, from the
  // recording itself (K = T - 1, N = 2 K): one period is y_0..y_K followed by y_{K-1}..y_1, and
  // sorting its products by the pairs of recorded samples they take gives, for 0 <= l <= K,
  //   R_l = 2 a_l + s_l + s_{2K-l} - 2 y_0 . y_l - 2 y_K . y_{K-l},
  // a_l = sum_i y_i . y_{i+l} the linear autocorrelation of y and s_m = sum_i y_i . y_{m-i} its
  // linear self-convolution (both over 0..K), and R_{N-l} = R_l. Both come from one FFT Y of y
  // zero-padded to a power of two M >= 2 T - 1 (no wrap): a = F^-1 |Y|^2, s = F^-1 Y^2 (half the
  // size the period itself would need), and with one inverse FFT: the sequence u_l = s_{N-l}
  // (mod M) has the spectrum e^{-2 pi i f N / M} conj(S_f) (s real), so 2 a_l + s_l + s_{N-l} =
  // F^-1 (2 |Y|^2 + S + e^{-2 pi i f N / M} conj(S)), S = Y^2, a real sequence (the spectrum is
  // Hermitian; at f = M / 2 the factor is (-1)^N = 1). Each axis has its mean removed first: L
  // reproduces constants, so the residual is the same, and the sums lose fewer digits.
  void autocorrelation() {
    const Eigen::Index count = ts_.size();
    const Eigen::Index last = count - 1;
    const Eigen::Index period = 2 * last;
    Eigen::Index size = 1;
    while (size < 2 * count - 1) size *= 2;
    // One FFT object per thread keeps its plans (twiddles) from recording to recording; the
    // half spectrum of a real input is all it needs (Y^2 is the half spectrum of a real s too).
    thread_local Eigen::FFT<double> fft(Eigen::FFT<double>::impl_type(),
                                        Eigen::FFT<double>::HalfSpectrum);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(size);
    Eigen::VectorXcd spectrum;
    Eigen::VectorXcd power = Eigen::VectorXcd::Zero(size / 2 + 1);
    Eigen::VectorXcd square = Eigen::VectorXcd::Zero(size / 2 + 1);
    Eigen::VectorXd ends = Eigen::VectorXd::Zero(last + 1);  // y_0 . y_l + y_K . y_{K-l}
    for (int c = 0; c < 3; ++c) {
      x.head(count) = ys_.col(c).array() - ys_.col(c).mean();
      ends += x(0) * x.head(count) + x(last) * x.head(count).reverse();
      fft.fwd(spectrum, x);
      power.real() += spectrum.cwiseAbs2();
      square += spectrum.cwiseProduct(spectrum);
    }
    const double turn = -2.0 * static_cast<double>(EIGEN_PI) * static_cast<double>(period) /
                        static_cast<double>(size);
    // e^{i turn f} by a rotation per step, exact (std::polar) every kAnchor steps: a sincos per
    // frequency was 8 % of the choice; the rounding a rotation adds is about 1e-16 per step.
    constexpr Eigen::Index kAnchor = 64;
    const std::complex<double> rotation = std::polar(1.0, turn);
    // (Products of finite numbers written out: std::complex's operator* checks for infinities.)
    const auto times = [](const std::complex<double>& a, const std::complex<double>& b) {
      return std::complex<double>(a.real() * b.real() - a.imag() * b.imag(),
                                  a.real() * b.imag() + a.imag() * b.real());
    };
    std::complex<double> shift;
    for (Eigen::Index f = 0; f <= size / 2; ++f) {
      shift = f % kAnchor == 0 ? std::polar(1.0, turn * static_cast<double>(f))
                               : times(shift, rotation);
      power(f) = 2.0 * power(f) + square(f) + times(shift, std::conj(square(f)));
    }
    Eigen::VectorXd sums;  // 2 a_l + s_l + s_{N-l}
    fft.inv(sums, power, size);
    lags_.resize(period);
    for (Eigen::Index l = 0; l <= last; ++l) lags_(l) = sums(l) - 2.0 * ends(l);
    for (Eigen::Index l = last + 1; l < period; ++l) lags_(l) = lags_(period - l);
  }

  const Eigen::VectorXd& ts_;
  const MatrixX3& ys_;
  double noise_;
  int degree_;
  double range_;              // range_of(ys_)
  double ends_reach_ = -1.0;  // the capped reach of ends_ (ends_at), -1: none yet
  Ends ends_;
  PeriodicRows& rows_;
  Eigen::VectorXd lags_;  // R_l, computed at the first candidate that uses them
};

}  // namespace

double noise_level(const Eigen::VectorXd& ts, const MatrixX3& ys) {
  check_sizes(ts, ys.rows());
  const Eigen::Index count = ts.size();
  const Eigen::Index points = kNoiseOrder + 1;
  if (count < points) return 0.0;
  // e_j = sum_k w_k y_{j+k} / |w|, w the weights of the order-4 derivative on the actual time
  // stamps (stencil_weights): zero for a cubic, and of variance sigma^2 for white noise of
  // variance sigma^2 on any grid. The mean of e^2 over the samples and axes estimates sigma^2
  // (Rice 1984 and Hall, Kay & Titterington 1990 use differences of this kind; the binomial
  // weights (1, -4, 6, -4, 1) / sqrt(70) of an even grid are the ones here).
  // On an even grid (evenly_spaced) every window has the weights of the exact grid, computed
  // once.
  Eigen::Matrix<double, kNoiseOrder + 1, 1> w;
  const double step = (ts(count - 1) - ts(0)) / static_cast<double>(count - 1);
  const bool even = evenly_spaced(ts);
  if (even) {
    const Eigen::VectorXd grid = Eigen::VectorXd::LinSpaced(points, 0.0, kNoiseOrder * step);
    stencil_weights(grid(kNoiseOrder / 2), grid, kNoiseOrder, w);
    w /= w.norm();
  }
  double squares = 0.0;
  if (even) {  // the same weights slid along each axis
    Eigen::VectorXd e(count - kNoiseOrder);
    for (int c = 0; c < 3; ++c) {
      detail::correlate(w.data(), points, ys.col(c).data(), count - kNoiseOrder, e.data());
      squares += e.squaredNorm();
    }
  }
  for (Eigen::Index j = 0; !even && j + points <= count; ++j) {
    stencil_weights(ts(j + kNoiseOrder / 2), ts.segment(j, points), kNoiseOrder, w);
    w /= w.norm();
    squares += (w.transpose() * ys.middleRows(j, points)).squaredNorm();
  }
  return std::sqrt(squares / (3.0 * static_cast<double>(count - kNoiseOrder)));
}

double noise_level(const Eigen::VectorXd& ts, const std::vector<Quat>& qs) {
  return noise_level(ts, orientation_curve(qs));
}

namespace {

// The size of the values a recording stores, against which their rounding is measured
// (choose_bandwidth): for positions their largest coordinate (a float's rounding grows with the
// value, not with the movement); for orientations 2 rad, the full angle of a unit quaternion's
// largest component.
double position_magnitude(const MatrixX3& ps) { return ps.cwiseAbs().maxCoeff(); }
constexpr double kOrientationMagnitude = 2.0;

// choose_bandwidth with the rows of the periodic C_p shared with other curves on ts, and the
// magnitude of the stored values.
double choose_bandwidth(const Eigen::VectorXd& ts, const MatrixX3& ys, double noise, int degree,
                        PeriodicRows& rows, double magnitude) {
  // Mallows' C_p (Technometrics 15, 1973) for the linear smoother L_sigma, the unbiased
  // estimate of its mean squared error: |y - L y|^2 + 2 noise^2 tr(L) - n noise^2 per axis,
  // minimized over the candidates and sigma = 0 (no smoothing: L = I, C_p = n noise^2). The
  // candidates are tried from the smallest and the search stops once C_p has risen twice.
  // Noise below this share of the movement's range, or of the values' magnitude, is the
  // rounding of the file's digits or of its float32 numbers (whose rounding has a standard
  // deviation of up to 2^-23 / sqrt(12) = 3.4e-8 of the value), or the leak of a smooth movement
  // into the differences: nothing that smoothing should average. (A float32 recording of a
  // clean movement 0.9 m from the base had a noise of 2.0e-8 m, 1.005e-7 of its range of 0.2 m.)
  constexpr double kCleanShare = 1e-7;
  if (!(noise > kCleanShare * std::max(range_of(ys), magnitude))) return 0.0;
  const double n = 3.0 * static_cast<double>(ts.size());
  const double variance = noise * noise;
  double best = 0.0;
  double best_cp = n * variance;
  int rises = 0;
  double previous = best_cp;
  MallowsCp mallows(ts, ys, noise, degree, rows);
  for (const double sigma : candidate_bandwidths(ts)) {
    const double cp = mallows(sigma, false);
    if (cp < best_cp) {
      best_cp = cp;
      best = sigma;
    }
    rises = cp > previous ? rises + 1 : 0;
    previous = cp;
    if (rises >= 2) break;
  }
  return best;
}

}  // namespace

double choose_bandwidth(const Eigen::VectorXd& ts, const MatrixX3& ys, double noise, int degree) {
  check_sizes(ts, ys.rows());
  check_options(SmoothingOptions{true, false, 1.0, degree});
  PeriodicRows rows(ts, degree);
  return choose_bandwidth(ts, ys, noise, degree, rows, position_magnitude(ys));
}

namespace {
// choose_bandwidth for the orientation curve of a recording.
double orientation_bandwidth(const Eigen::VectorXd& ts, const MatrixX3& curve, double noise,
                             int degree) {
  PeriodicRows rows(ts, degree);
  return choose_bandwidth(ts, curve, noise, degree, rows, kOrientationMagnitude);
}
}  // namespace

SmoothingChoice choose_smoothing(const Eigen::VectorXd& ts, const MatrixX3& ps,
                                 const std::vector<Quat>& qs, const SmoothingOptions& options) {
  SmoothingChoice out;
  if (!options.enabled) return out;
  check_options(options);
  check_sizes(ts, ps.rows());
  check_sizes(ts, static_cast<Eigen::Index>(qs.size()));
  out.noise_position = noise_level(ts, ps);
  const MatrixX3 curve = orientation_curve(qs);
  out.noise_orientation = noise_level(ts, curve);
  if (options.automatic) {
    PeriodicRows rows(ts, options.degree);
    out.position_s =
        choose_bandwidth(ts, ps, out.noise_position, options.degree, rows, position_magnitude(ps));
    out.orientation_s = choose_bandwidth(ts, curve, out.noise_orientation, options.degree, rows,
                                         kOrientationMagnitude);
  } else {
    out.position_s = options.bandwidth_s;
    out.orientation_s = options.bandwidth_s;
  }
  if (out.position_s > 0.0) {
    const Ends ends = ends_of(ts, ps, out.position_s, out.noise_position);
    out.position_rest = {ends.rest_start, ends.rest_end};
  }
  if (out.orientation_s > 0.0) {
    const Ends ends = ends_of(ts, curve, out.orientation_s, out.noise_orientation);
    out.orientation_rest = {ends.rest_start, ends.rest_end};
  }
  return out;
}

namespace {

// Positions smoothed at sigma (> 0) with the ends `ends`: smooth_reflected, and each moving end
// kept as recorded (keep_ends).
MatrixX3 smooth_positions_at(const Eigen::VectorXd& ts, const MatrixX3& ps, double sigma,
                             int degree, const Ends& ends) {
  MatrixX3 out = smooth_reflected(ts, ps, sigma, degree, ends, nullptr);
  const Eigen::Index last = ts.size() - 1;
  keep_ends(ts, kWindowSigmas * sigma,
            ends.rest_start ? Eigen::Vector3d::Zero()
                            : Eigen::Vector3d((ps.row(0) - out.row(0)).transpose()),
            ends.rest_end ? Eigen::Vector3d::Zero()
                          : Eigen::Vector3d((ps.row(last) - out.row(last)).transpose()),
            [&](Eigen::Index j, const Eigen::Vector3d& d) { out.row(j) += d.transpose(); });
  if (!ends.rest_start) out.row(0) = ps.row(0);
  if (!ends.rest_end) out.row(last) = ps.row(last);
  return out;
}

// Orientations smoothed at sigma (> 0) with the ends `ends` (of their orientation_curve) in charts
// every `block` samples (smooth_orientations_in_charts), each moving end kept as recorded.
std::vector<Quat> smooth_orientations_at(const Eigen::VectorXd& ts, const std::vector<Quat>& qs,
                                         double sigma, int degree, const Ends& ends,
                                         Eigen::Index block) {
  const auto count = static_cast<Eigen::Index>(qs.size());
  const double reach = kWindowSigmas * sigma;
  const Mirror mirror = mirror_of(ts, sigma, ends);
  const MirroredOrientations ext(qs, mirror);
  const Eigen::VectorXd ext_ts = reflected_times(ts, mirror);
  Smoother smoother(ext_ts, SmoothingOptions{true, false, sigma, degree});
  // The default blocks of the charts: three times the shared row's half width, or one
  // chart per sample where there is no shared row (an uneven grid: each sample has its own row
  // anyway, the logs are not what dominates) or where the window is a few samples (h < 4: too
  // short a block for a transition, and few logs per sample anyway).
  if (block <= 0) block = smoother.half() >= 4 ? 3 * smoother.half() : 1;
  std::vector<Quat> out = block == 1
                              ? smooth_in_own_charts(ext, smoother, mirror.before, count)
                              : smooth_in_block_charts(ext, smoother, mirror.before, count, block);
  for (Eigen::Index j = 0; j < count; ++j) {
    if (qdot(out[j], qs[j]) < 0.0) out[j].coeffs() = -out[j].coeffs();  // the sign of q_j
  }
  // Keep the moving ends, as for positions, with the corrections as world-frame rotation
  // vectors.
  keep_ends(
      ts, reach,
      ends.rest_start ? Eigen::Vector3d::Zero()
                      : rotation_vector(qmul(qs.front(), qconj(out.front()))),
      ends.rest_end ? Eigen::Vector3d::Zero() : rotation_vector(qmul(qs.back(), qconj(out.back()))),
      [&](Eigen::Index j, const Eigen::Vector3d& d) {
        out[j] = qmul(from_rotation_vector(d), out[j]);
      });
  if (!ends.rest_start) out.front() = qs.front();
  if (!ends.rest_end) out.back() = qs.back();
  return out;
}

}  // namespace

MatrixX3 smooth_positions(const Eigen::VectorXd& ts, const MatrixX3& ps,
                          const SmoothingOptions& options) {
  if (!options.enabled) return ps;
  check_options(options);
  check_sizes(ts, ps.rows());
  const double noise = noise_level(ts, ps);
  const double sigma =
      options.automatic ? choose_bandwidth(ts, ps, noise, options.degree) : options.bandwidth_s;
  if (sigma == 0.0) return ps;
  return smooth_positions_at(ts, ps, sigma, options.degree, ends_of(ts, ps, sigma, noise));
}

MatrixX3 smooth_positions(const Eigen::VectorXd& ts, const MatrixX3& ps,
                          const SmoothingChoice& choice, int degree) {
  if (choice.position_s == 0.0) return ps;
  check_options(SmoothingOptions{true, false, choice.position_s, degree});
  check_sizes(ts, ps.rows());
  return smooth_positions_at(ts, ps, choice.position_s, degree,
                             Ends{choice.position_rest[0], choice.position_rest[1]});
}

std::vector<Quat> smooth_orientations(const Eigen::VectorXd& ts, const std::vector<Quat>& qs,
                                      const SmoothingOptions& options) {
  return detail::smooth_orientations_in_charts(ts, qs, options, 0);
}

std::vector<Quat> smooth_orientations(const Eigen::VectorXd& ts, const std::vector<Quat>& qs,
                                      const SmoothingChoice& choice, int degree) {
  if (choice.orientation_s == 0.0) return qs;
  check_options(SmoothingOptions{true, false, choice.orientation_s, degree});
  check_sizes(ts, static_cast<Eigen::Index>(qs.size()));
  return smooth_orientations_at(ts, qs, choice.orientation_s, degree,
                                Ends{choice.orientation_rest[0], choice.orientation_rest[1]}, 0);
}

namespace detail {

double mallows_cp(const Eigen::VectorXd& ts, const MatrixX3& ys, double noise, double sigma,
                  int degree, bool direct, bool* periodic) {
  check_sizes(ts, ys.rows());
  check_options(SmoothingOptions{true, false, sigma, degree});
  PeriodicRows rows(ts, degree);
  return MallowsCp(ts, ys, noise, degree, rows)(sigma, direct, periodic);
}

std::vector<Quat> smooth_orientations_in_charts(const Eigen::VectorXd& ts,
                                                const std::vector<Quat>& qs,
                                                const SmoothingOptions& options,
                                                Eigen::Index block) {
  if (!options.enabled) return qs;
  check_options(options);
  check_sizes(ts, static_cast<Eigen::Index>(qs.size()));
  const MatrixX3 curve = orientation_curve(qs);
  const double noise = noise_level(ts, curve);
  const double sigma = options.automatic ? orientation_bandwidth(ts, curve, noise, options.degree)
                                         : options.bandwidth_s;
  if (sigma == 0.0) return qs;
  return smooth_orientations_at(ts, qs, sigma, options.degree, ends_of(ts, curve, sigma, noise),
                                block);
}

}  // namespace detail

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
