#include "cdmp/basis.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include "basis_windows.hpp"
#include "cdmp/error.hpp"
#include "gaussian_kernels.hpp"

namespace cdmp {

namespace {

// std::exp of an argument below this is exactly 0 in double (the smallest subnormal is
// exp(-744.44)), so it is not called: glibc's underflow path is slow.
constexpr double kExpUnderflow = -745.2;

}  // namespace

Basis::Basis(int n, double alpha_x) {
  if (n < 2) throw UsageError("a DMP basis needs at least 2 kernels, got " + std::to_string(n));
  if (!(alpha_x > 0.0) || !std::isfinite(alpha_x)) {
    throw UsageError("alpha_x must be a finite number > 0, got " + std::to_string(alpha_x));
  }
  centers_.resize(n);
  widths_.resize(n);
  for (int i = 0; i < n; ++i) {
    centers_(i) = std::exp(-alpha_x * i / (n - 1));  // Eq. 5: c_i = exp(-alpha_x (i-1)/(N-1))
  }
  for (int i = 0; i + 1 < n; ++i) {
    const double gap = centers_(i + 1) - centers_(i);
    widths_(i) = 1.0 / (gap * gap);  // Eq. 5: h_i = 1/(c_{i+1} - c_i)^2
  }
  widths_(n - 1) = widths_(n - 2);  // Eq. 5: h_N = h_{N-1}
  windows_ = std::make_shared<const detail::KernelWindows>(centers_, widths_);
}

Basis::Basis(Eigen::VectorXd centers, Eigen::VectorXd widths)
    : centers_(std::move(centers)), widths_(std::move(widths)) {
  if (centers_.size() < 2) {
    throw DataError("",
                    "a DMP basis needs at least 2 kernels, got " + std::to_string(centers_.size()));
  }
  if (widths_.size() != centers_.size()) {
    throw DataError("", std::to_string(centers_.size()) + " centers but " +
                            std::to_string(widths_.size()) + " widths");
  }
  if (!centers_.allFinite()) throw DataError("", "basis centers are not all finite");
  for (Eigen::Index i = 0; i < widths_.size(); ++i) {
    if (!std::isfinite(widths_(i)) || !(widths_(i) > 0.0)) {
      throw DataError("", "basis width " + std::to_string(i) + " must be finite and > 0, got " +
                              std::to_string(widths_(i)));
    }
  }
  windows_ = std::make_shared<const detail::KernelWindows>(centers_, widths_);
}

void Basis::regressors(double x, Eigen::Ref<Eigen::VectorXd> out) const {
  // Every kernel of Eq. 5 with the largest factored out (the normalization does not see it, and
  // exp(0) = 1 in the sum can never underflow), by std::exp: the reference the active ranges and
  // the vectorized kernels are tested against. Below kExpUnderflow exp is exactly 0, and glibc
  // takes a slow path to say so.
  const double sum = detail::gaussian_kernels_scalar(centers_.data(), widths_.data(), x, size(),
                                                     kExpUnderflow, out.data());
  out *= x / sum;  // Eq. 4 / Eq. 25: psi_i(x) x / sum_j psi_j(x)
}

Basis::KernelRange Basis::active_regressors(double x, Eigen::Ref<Eigen::VectorXd> out) const {
  Eigen::Index hint = windows_ ? windows_->locate(centers_, x) : 0;
  double sum = 0.0;
  const KernelRange range = active_kernels(x, out.data(), sum, hint);
  // Eq. 4 / Eq. 25: psi_i(x) x / sum_j psi_j(x)
  out.segment(range.first, range.count) *= x / sum;
  return range;
}

Basis::KernelRange Basis::active_kernels(double x, double* psi, double& sum,
                                         Eigen::Index& hint) const {
  KernelRange range{0, centers_.size()};
  if (windows_) {
    hint = windows_->walk(centers_, x, hint);
    range = windows_->around(centers_, widths_, x, hint);
  }
  // Eq. 5 over the range. The largest exponent is factored out (the normalization does not see
  // it), so exp(0) = 1 is in the sum, which can never underflow.
  sum = detail::gaussian_kernels(centers_.data() + range.first, widths_.data() + range.first, x,
                                 range.count, kLogKernelCutoff, psi + range.first);
  return range;
}

namespace detail {

KernelWindows::KernelWindows(const Eigen::VectorXd& centers, const Eigen::VectorXd& widths) {
  const Eigen::Index n = centers.size();
  decreasing = true;
  for (Eigen::Index i = 0; i + 1 < n; ++i) decreasing = decreasing && centers(i + 1) < centers(i);
  min_below.resize(n);
  min_above.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    min_below(i) = i == 0 ? widths(i) : std::min(min_below(i - 1), widths(i));
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    min_above(i) = i == n - 1 ? widths(i) : std::min(min_above(i + 1), widths(i));
  }
  // For a phase between two centers, c_{k-1} > x >= c_k, the largest exponent of Eq. 5 is at
  // least that of the nearer of the two kernels, whose smallest value over the interval is where
  // their exponents cross: -(s_k s_{k-1} (c_{k-1} - c_k) / (s_k + s_{k-1}))^2, s = sqrt(h). A
  // kernel j further out has an exponent of at most -h_j (distance from c_j to the interval)^2.
  // Kernels for which even these bounds are past the cutoff are never active in the interval; the
  // window holds all others, so around() can evaluate a fixed range instead of searching
  // outwards (fewer branches in a control loop's step). The scan is O(N^2), so very large bases
  // keep the search.
  constexpr Eigen::Index kMaxWindowedKernels = 4096;
  if (!decreasing || n > kMaxWindowedKernels) return;
  windows.assign(static_cast<std::size_t>(n), Basis::KernelRange{});
  const double margin = 1e-6;  // in the exponent: keep kernels at the cutoff's edge (superset)
  for (Eigen::Index k = 1; k < n; ++k) {
    const double upper = centers(k - 1);
    const double lower = centers(k);
    const double sa = std::sqrt(widths(k - 1));
    const double sb = std::sqrt(widths(k));
    const double cross = sa * sb * (upper - lower) / (sa + sb);
    const double least_top = -cross * cross;
    Eigen::Index lo = k - 1;
    Eigen::Index hi = k;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double gap =
          j < k ? std::max(0.0, centers(j) - upper) : std::max(0.0, lower - centers(j));
      if (-widths(j) * gap * gap - least_top > Basis::kLogKernelCutoff - margin) {
        lo = std::min(lo, j);
        hi = std::max(hi, j);
      }
    }
    windows[static_cast<std::size_t>(k)] = {lo, hi - lo + 1};
  }
}

Eigen::Index KernelWindows::locate(const Eigen::VectorXd& centers, double x) const {
  if (!decreasing || !std::isfinite(x)) return 0;
  const double* first = centers.data();
  return std::lower_bound(first, first + centers.size(), x, std::greater<double>()) - first;
}

Eigen::Index KernelWindows::walk(const Eigen::VectorXd& centers, double x,
                                 Eigen::Index hint) const {
  const Eigen::Index n = centers.size();
  Eigen::Index k = std::clamp<Eigen::Index>(hint, 0, n);
  if (decreasing && std::isfinite(x)) {
    // Walk from the hint to the first center <= x; NaN stops at once and every kernel is used.
    while (k < n && centers(k) > x) ++k;
    while (k > 0 && centers(k - 1) <= x) --k;
  }
  return k;
}

Basis::KernelRange KernelWindows::around(const Eigen::VectorXd& centers,
                                         const Eigen::VectorXd& widths, double x,
                                         Eigen::Index k) const {
  const Eigen::Index n = centers.size();
  if (!windows.empty() && k >= 1 && k < n && std::isfinite(x)) {
    return windows[static_cast<std::size_t>(k)];  // every kernel that can be active
  }
  if (!decreasing || !std::isfinite(x)) return {0, n};
  const auto exponent = [&](Eigen::Index i) {  // Eq. 5: -h_i (x - c_i)^2
    const double d = x - centers(i);
    return -widths(i) * d * d;
  };
  // Start from the kernels on both sides of x (c_{k-1} > x >= c_k).
  Eigen::Index lo = std::max<Eigen::Index>(k - 1, 0);
  Eigen::Index hi = std::min(k, n - 1);
  double top = std::max(exponent(lo), exponent(hi));
  // Outwards: every kernel j < lo has c_j > c_lo >= x... so -h_j (x - c_j)^2 <=
  // -min_below(lo - 1) (x - c_{lo-1})^2, and likewise above hi; stop when that bound is past
  // the cutoff of the largest exponent so far (the true largest is only larger).
  while (lo > 0) {
    const double d = x - centers(lo - 1);
    if (-min_below(lo - 1) * d * d - top <= Basis::kLogKernelCutoff) break;
    --lo;
    top = std::max(top, exponent(lo));
  }
  while (hi + 1 < n) {
    const double d = x - centers(hi + 1);
    if (-min_above(hi + 1) * d * d - top <= Basis::kLogKernelCutoff) break;
    ++hi;
    top = std::max(top, exponent(hi));
  }
  return {lo, hi - lo + 1};
}

}  // namespace detail

}  // namespace cdmp
