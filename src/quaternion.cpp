#include "cdmp/quaternion.hpp"

#include <cmath>

namespace cdmp {

namespace {
// Below this |v| the Taylor series sin(n)/n = 1 - n^2/6 is exact to double precision (the next
// term n^4/120 < 1e-26); above it the direct quotient has no cancellation.
constexpr double kExpSeriesBelow = 1e-6;
}  // namespace

Eigen::Vector3d qlog(const Quat& q) {
  const Eigen::Vector3d u = q.vec();
  const double n = u.norm();
  if (n == 0.0) return Eigen::Vector3d::Zero();  // Eq. 8, "otherwise" branch.
  // atan2 instead of Eq. 8's arccos(v): no loss near identity, no NaN for |w| > 1 from rounding,
  // and independent of a small error in |q|.
  return (std::atan2(n, q.w()) / n) * u;
}

Eigen::Vector3d qlog_short(const Quat& q) {
  // std::signbit folds w = -0.0 too; both representatives have |log| = pi/2 there.
  if (std::signbit(q.w())) return qlog(Quat(-q.w(), -q.x(), -q.y(), -q.z()));
  return qlog(q);
}

Quat qexp(const Eigen::Vector3d& v) {
  const double n = v.norm();
  const double sinc = n < kExpSeriesBelow ? 1.0 - n * n / 6.0 : std::sin(n) / n;  // Eq. 10
  const Eigen::Vector3d u = sinc * v;
  return Quat(std::cos(n), u.x(), u.y(), u.z());
}

Eigen::Vector3d rotation_vector(const Quat& q) { return 2.0 * qlog_short(q); }

Quat from_rotation_vector(const Eigen::Vector3d& r) { return qexp(0.5 * r); }

Eigen::Vector3d log_difference(const Quat& q2, const Quat& q1) {
  return qlog_short(q2 * q1.conjugate());
}

double distance(const Quat& q1, const Quat& q2) {
  return 2.0 * log_difference(q2, q1).norm();  // Eq. 9
}

Quat slerp(const Quat& q0, const Quat& q1, double t) {
  // q(t) = exp(t log(q1 * conj(q0))) * q0, the shorter arc (the difference is folded).
  return qexp(t * log_difference(q1, q0)) * q0;
}

void make_sign_continuous(std::vector<Quat>& qs) {
  for (std::size_t j = 1; j < qs.size(); ++j) {
    if (qdot(qs[j], qs[j - 1]) < 0.0) qs[j].coeffs() = -qs[j].coeffs();
  }
}

bool is_unit(const Quat& q, double tol) { return std::abs(q.norm() - 1.0) <= tol; }

}  // namespace cdmp
