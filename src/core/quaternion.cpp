#include "cdmp/quaternion.hpp"

#include <cmath>

namespace cdmp {

namespace {

// Below this |v| (|v|^2 < 1/256) cos|v| and sin|v| / |v| are their Taylor series to the |v|^8
// terms: the first term left out is below |v|^10 / 10! < 3e-19, far under the rounding of 1, and
// neither a square root nor a sin/cos call is needed (the DMP's Eq. 11 step takes |v| ~ 1e-3).
constexpr double kExpSeriesBelow = 1.0 / 16.0;
// Below this |u| / w (w > 0) the half angle atan2(|u|, w) / |u| is [atan(s) / s] / w with
// s = |u| / w, by its series to the s^16 term: the first term left out is below s^18 / 19
// < 3e-18 relative, so the result is atan2's to rounding, without atan2 or a square root. Every
// difference of nearby orientations (smoothing windows, derivatives, a DMP near its goal) is here.
constexpr double kLogSeriesBelow = 1.0 / 8.0;

// atan(s) / s for s^2 = s2 <= kLogSeriesBelow^2: sum_m (-1)^m s^2m / (2m + 1), m = 0..8, by Horner.
double atan_ratio_series(double s2) {
  constexpr double kTerms[] = {1.0,         -1.0 / 3.0, 1.0 / 5.0,   -1.0 / 7.0, 1.0 / 9.0,
                               -1.0 / 11.0, 1.0 / 13.0, -1.0 / 15.0, 1.0 / 17.0};
  double sum = kTerms[8];
  for (int m = 7; m >= 0; --m) sum = kTerms[m] + s2 * sum;
  return sum;
}

}  // namespace

Eigen::Vector3d qlog(const Quat& q) {
  const Eigen::Vector3d u = q.vec();
  const double n2 = u.squaredNorm();
  if (n2 == 0.0) return Eigen::Vector3d::Zero();  // Eq. 8, "otherwise" branch.
  const double w = q.w();
  if (w > 0.0 && n2 <= kLogSeriesBelow * kLogSeriesBelow * w * w) {
    return (atan_ratio_series(n2 / (w * w)) / w) * u;
  }
  // atan2 instead of Eq. 8's arccos(v): no loss near identity, no NaN for |w| > 1 from rounding,
  // and independent of a small error in |q|.
  const double n = std::sqrt(n2);
  return (std::atan2(n, w) / n) * u;
}

Eigen::Vector3d qlog_short(const Quat& q) {
  // std::signbit folds w = -0.0 too; both representatives have |log| = pi/2 there.
  if (std::signbit(q.w())) return qlog(Quat(-q.w(), -q.x(), -q.y(), -q.z()));
  return qlog(q);
}

Quat qexp(const Eigen::Vector3d& v) {
  // Eq. 10: (cos|v|, sin|v| v / |v|).
  const double n2 = v.squaredNorm();
  double cosine = 0.0;
  double sinc = 0.0;  // sin|v| / |v|
  if (n2 < kExpSeriesBelow * kExpSeriesBelow) {
    // 1 - n^2/2! + n^4/4! - n^6/6! + n^8/8! and 1 - n^2/3! + n^4/5! - n^6/7! + n^8/9!.
    cosine =
        1.0 - n2 * 0.5 *
                  (1.0 - n2 * (1.0 / 12.0) * (1.0 - n2 * (1.0 / 30.0) * (1.0 - n2 * (1.0 / 56.0))));
    sinc =
        1.0 - n2 * (1.0 / 6.0) *
                  (1.0 - n2 * (1.0 / 20.0) * (1.0 - n2 * (1.0 / 42.0) * (1.0 - n2 * (1.0 / 72.0))));
  } else {
    const double n = std::sqrt(n2);
    cosine = std::cos(n);
    sinc = std::sin(n) / n;
  }
  const Eigen::Vector3d u = sinc * v;
  return Quat(cosine, u.x(), u.y(), u.z());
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
