#include "cdmp/dmp.hpp"

#include <cmath>
#include <utility>

#include "cdmp/error.hpp"

namespace cdmp {

double phase(double t, double tau, double alpha_x) {
  return std::exp(-alpha_x * t / tau);  // Eq. 3 solved with x(0) = 1 (Eq. 20)
}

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
}

void Basis::regressors(double x, Eigen::Ref<Eigen::VectorXd> out) const {
  // Exponents of Eq. 5; the normalization psi_i / sum psi_j is unchanged by a common factor, so
  // the largest exponent is factored out: exp(0) = 1 is in the sum, which can never underflow.
  const Eigen::Index n = centers_.size();
  double top = -INFINITY;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = x - centers_(i);
    out(i) = -widths_(i) * d * d;
    if (out(i) > top) top = out(i);
  }
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    out(i) = std::exp(out(i) - top);
    sum += out(i);
  }
  out *= x / sum;  // Eq. 4 / Eq. 25: psi_i(x) x / sum_j psi_j(x)
}

}  // namespace cdmp
