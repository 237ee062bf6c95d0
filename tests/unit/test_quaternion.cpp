// Unit tests of cdmp/quaternion.hpp. Every property runs over a fixture list of hard rotations
// (identity, tiny angles, near and at pi, w < 0, w = -0.0) and over seeded random rotations.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "cdmp/quaternion.hpp"

using cdmp::Quat;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A rotation by `angle` (radians) about `axis`, built from the axis-angle definition
// q = (cos(angle/2), sin(angle/2) n) directly, independent of qexp.
Quat axis_angle(double angle, Vector3d axis) {
  axis.normalize();
  const double s = std::sin(angle / 2);
  return cdmp::quat_wxyz(std::cos(angle / 2), s * axis.x(), s * axis.y(), s * axis.z());
}

Quat negated(const Quat& q) { return cdmp::quat_wxyz(-q.w(), -q.x(), -q.y(), -q.z()); }

// The hard cases every property is checked on.
std::vector<Quat> hard_rotations() {
  const Vector3d tilted(0.3, -0.5, 0.8);
  std::vector<Quat> qs = {
      cdmp::quat_identity(),
      axis_angle(1e-12, tilted),
      axis_angle(1e-8, Vector3d::UnitX()),
      axis_angle(0.5, tilted),
      axis_angle(kPi / 2, Vector3d::UnitY()),
      axis_angle(kPi - 1e-6, tilted),
      axis_angle(kPi, Vector3d::UnitZ()),    // w = cos(pi/2): about 6e-17
      cdmp::quat_wxyz(-0.0, 0.0, 0.0, 1.0),  // exactly pi, w = -0.0
      cdmp::quat_wxyz(0.0, 0.6, 0.0, 0.8),   // exactly pi, w = +0.0
      negated(axis_angle(0.7, tilted)),      // w < 0
      negated(cdmp::quat_identity()),        // -1
  };
  std::mt19937 rng(20161115);
  std::normal_distribution<double> n01;
  for (int i = 0; i < 20; ++i) {
    Quat q = cdmp::quat_wxyz(n01(rng), n01(rng), n01(rng), n01(rng));
    q.normalize();
    qs.push_back(q);
  }
  return qs;
}

// Same orientation: q1 = +-q2.
bool same_orientation(const Quat& a, const Quat& b, double tol) {
  return (a.coeffs() - b.coeffs()).norm() <= tol || (a.coeffs() + b.coeffs()).norm() <= tol;
}

}  // namespace

TEST_CASE("named constructors state the component order", "[quaternion]") {
  const Quat a = cdmp::quat_wxyz(0.1, 0.2, 0.3, 0.4);
  CHECK(a.w() == 0.1);
  CHECK(a.x() == 0.2);
  CHECK(a.y() == 0.3);
  CHECK(a.z() == 0.4);
  const Quat b = cdmp::quat_xyzw(0.2, 0.3, 0.4, 0.1);
  CHECK(b.coeffs() == a.coeffs());
  CHECK(cdmp::to_wxyz(a) == Eigen::Vector4d(0.1, 0.2, 0.3, 0.4));
  CHECK(cdmp::quat_from_wxyz(Eigen::Vector4d(0.1, 0.2, 0.3, 0.4)).coeffs() == a.coeffs());
}

TEST_CASE("qmul is the Hamilton product of Eq. 7", "[quaternion]") {
  // Eq. 7 written out on components, independent of Eigen's operator*.
  const Quat q1 = cdmp::quat_wxyz(0.5, -0.1, 0.7, 0.2);
  const Quat q2 = cdmp::quat_wxyz(-0.3, 0.4, 0.1, -0.9);
  const Vector3d u1 = q1.vec(), u2 = q2.vec();
  const double v = q1.w() * q2.w() - u1.dot(u2);
  const Vector3d u = q1.w() * u2 + q2.w() * u1 + u1.cross(u2);
  const Quat p = cdmp::qmul(q1, q2);
  CHECK(p.w() == Approx(v / std::hypot(v, u.norm())).margin(1e-15));
  CHECK((p.vec() - u / std::hypot(v, u.norm())).norm() < 1e-15);
  CHECK(((q1 * q2).coeffs() - Eigen::Vector4d(u.x(), u.y(), u.z(), v)).norm() < 1e-15);
}

TEST_CASE("product matches rotation matrices", "[quaternion]") {
  const auto qs = hard_rotations();
  for (std::size_t i = 0; i < qs.size(); ++i) {
    for (std::size_t j = 0; j < qs.size(); j += 3) {
      const Eigen::Matrix3d r = qs[i].toRotationMatrix() * qs[j].toRotationMatrix();
      const Eigen::Matrix3d rq = cdmp::qmul(qs[i], qs[j]).toRotationMatrix();
      CHECK((r - rq).norm() < 1e-14);
    }
  }
}

TEST_CASE("qexp(qlog(q)) = +-q on the hard rotations", "[quaternion]") {
  for (const Quat& q : hard_rotations()) {
    INFO("q = " << cdmp::to_wxyz(q).transpose());
    const Vector3d v = cdmp::qlog(q);
    CHECK(std::isfinite(v.norm()));
    CHECK(v.norm() <= kPi + 1e-15);
    CHECK(same_orientation(cdmp::qexp(v), q, 1e-15 * 8));
    const Vector3d vs = cdmp::qlog_short(q);
    CHECK(vs.norm() <= kPi / 2 + 1e-15);
    CHECK(same_orientation(cdmp::qexp(vs), q, 1e-15 * 8));
  }
}

TEST_CASE("qlog(qexp(v)) = v for |v| < pi/2", "[quaternion]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Vector3d> vs = {Vector3d::Zero(), Vector3d(1e-12, 0, 0), Vector3d(0, -1e-300, 0),
                              Vector3d(0, 0, kPi / 2 - 1e-9)};
  for (int i = 0; i < 50; ++i) {
    Vector3d v(unit(rng), unit(rng), unit(rng));
    vs.push_back(v.normalized() * (kPi / 2 - 1e-6) * std::abs(unit(rng)));
  }
  for (const Vector3d& v : vs) {
    INFO("v = " << v.transpose());
    const Vector3d back = cdmp::qlog(cdmp::qexp(v));
    CHECK((back - v).norm() <= 1e-15 * std::max(1.0, v.norm()) * 4);
    // Relative accuracy near zero: the small-angle branch must not lose digits.
    if (v.norm() > 0) CHECK((back - v).norm() <= 1e-14 * v.norm());
  }
}

TEST_CASE("qlog is the half angle and rotation_vector the full angle", "[quaternion]") {
  const Vector3d axis = Vector3d(1, 2, 2) / 3.0;
  const Quat q = axis_angle(0.8, axis);
  CHECK((cdmp::qlog(q) - 0.4 * axis).norm() < 1e-15);
  CHECK((cdmp::rotation_vector(q) - 0.8 * axis).norm() < 1e-15);
  CHECK(same_orientation(cdmp::from_rotation_vector(0.8 * axis), q, 1e-15));
  // Near identity, where Eq. 8's arccos would lose half the digits.
  const Quat tiny = axis_angle(1e-12, axis);
  CHECK((cdmp::rotation_vector(tiny) - 1e-12 * axis).norm() < 1e-27);
}

TEST_CASE("log never yields NaN for |w| slightly above 1", "[quaternion]") {
  const Quat q = cdmp::quat_wxyz(1.0 + 4e-16, 1e-9, 0.0, 0.0);
  const Vector3d v = cdmp::qlog(q);
  CHECK(std::isfinite(v.x()));
  CHECK(v.x() == Approx(1e-9).epsilon(1e-12));
  const Quat r = cdmp::quat_wxyz(-1.0 - 4e-16, 0.0, 0.0, 0.0);
  CHECK(cdmp::qlog(r).norm() == 0.0);
  CHECK(cdmp::qlog_short(r).norm() == 0.0);
}

TEST_CASE("exp(0) is the identity (Eq. 10's misprint)", "[quaternion]") {
  const Quat q = cdmp::qexp(Vector3d::Zero());
  CHECK(q.w() == 1.0);
  CHECK(q.vec().norm() == 0.0);
}

TEST_CASE("distance (Eq. 9) is symmetric, sign-invariant and the rotation angle", "[quaternion]") {
  const auto qs = hard_rotations();
  for (const Quat& a : qs) {
    CHECK(cdmp::distance(a, a) == Approx(0.0).margin(1e-15));
    CHECK(cdmp::distance(a, negated(a)) == Approx(0.0).margin(1e-15));
    for (const Quat& b : qs) {
      const double d = cdmp::distance(a, b);
      CHECK(d >= 0.0);
      CHECK(d <= kPi + 1e-15);
      CHECK(d == Approx(cdmp::distance(b, a)).margin(1e-14));
      CHECK(d == Approx(cdmp::distance(negated(a), b)).margin(1e-14));
      CHECK(d == Approx(cdmp::distance(a, negated(b))).margin(1e-14));
      // Independent reference: the angle of the relative rotation matrix.
      const Eigen::Matrix3d rel = b.toRotationMatrix() * a.toRotationMatrix().transpose();
      const double c = std::clamp((rel.trace() - 1.0) / 2.0, -1.0, 1.0);
      CHECK(d == Approx(std::acos(c)).margin(2e-7));  // acos loses digits near 0 and pi
    }
  }
  const Vector3d axis = Vector3d(0.2, 0.3, -0.9).normalized();
  CHECK(cdmp::distance(cdmp::quat_identity(), axis_angle(0.3, axis)) == Approx(0.3).epsilon(1e-14));
  // 2.5 rad one way is 2pi - 2.5 the other: the shorter way wins.
  CHECK(cdmp::distance(cdmp::quat_identity(), axis_angle(2 * kPi - 2.5, axis)) ==
        Approx(2.5).epsilon(1e-14));
}

TEST_CASE("slerp follows the shorter great arc", "[quaternion]") {
  const Vector3d axis = Vector3d(0.5, -0.5, 0.7).normalized();
  const Quat q0 = axis_angle(0.3, Vector3d(1, 0, 0));
  const Quat q1 = axis_angle(1.1, axis) * q0;
  CHECK(same_orientation(cdmp::slerp(q0, q1, 0.0), q0, 1e-15));
  CHECK(same_orientation(cdmp::slerp(q0, q1, 1.0), q1, 1e-14));
  CHECK(same_orientation(cdmp::slerp(q0, q1, 0.25), axis_angle(0.275, axis) * q0, 1e-14));
  // The other sign of q1 gives the same path.
  CHECK(same_orientation(cdmp::slerp(q0, negated(q1), 0.6), cdmp::slerp(q0, q1, 0.6), 1e-14));
  CHECK(cdmp::qdot(cdmp::slerp(q0, negated(q1), 1.0), q0) > 0.0);
}

TEST_CASE("make_sign_continuous removes hemisphere jumps", "[quaternion]") {
  std::vector<Quat> qs;
  const Vector3d axis = Vector3d(0.1, 0.9, 0.3).normalized();
  for (int j = 0; j <= 100; ++j) {
    Quat q = axis_angle(0.06 * j, axis);
    if (j % 3 == 1) q = negated(q);
    qs.push_back(q);
  }
  const Quat first = qs.front();
  cdmp::make_sign_continuous(qs);
  CHECK(qs.front().coeffs() == first.coeffs());
  for (std::size_t j = 1; j < qs.size(); ++j) CHECK(cdmp::qdot(qs[j], qs[j - 1]) > 0.0);
  for (std::size_t j = 0; j < qs.size(); ++j)
    CHECK(same_orientation(qs[j], axis_angle(0.06 * static_cast<double>(j), axis), 1e-15));
}

TEST_CASE("unit norm survives 1e5 chained products", "[quaternion]") {
  const Quat step = axis_angle(0.001, Vector3d(0.3, 0.4, -0.5));
  Quat q = cdmp::quat_identity();
  for (int i = 0; i < 100000; ++i)
    q = cdmp::qmul(cdmp::qexp(Vector3d(1e-4, -2e-4, 5e-5)), q) * step;
  CHECK(cdmp::is_unit(q, 1e-12));
}

TEST_CASE("qlog and qexp near identity (their series) equal the atan2 and sin/cos forms",
          "[quaternion]") {
  // Both sides of the series thresholds (|u| / w = 1/8 for qlog, |v| = 1/16 for qexp), down to
  // tiny angles, in seeded random directions; also a non-unit quaternion (qlog ignores |q|).
  std::mt19937_64 engine(29);
  std::uniform_real_distribution<double> component(-1.0, 1.0);
  double worst_log = 0.0;
  double worst_exp = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const Vector3d n =
        Vector3d(component(engine), component(engine), component(engine)).normalized();
    const double half = std::atan(1.0 / 8.0) * std::pow(10.0, -6.0 * (i % 400) / 400.0) *
                        (1.0 + 0.2 * component(engine));
    const double scale = i % 2 == 0 ? 1.0 : 1.7;
    const Quat q = cdmp::quat_wxyz(scale * std::cos(half), scale * std::sin(half) * n.x(),
                                   scale * std::sin(half) * n.y(), scale * std::sin(half) * n.z());
    const double norm_u = q.vec().norm();
    const Vector3d by_atan2 = (std::atan2(norm_u, q.w()) / norm_u) * q.vec();
    worst_log = std::max(worst_log, (cdmp::qlog(q) - by_atan2).norm() / by_atan2.norm());

    const Vector3d v = 4.0 * half * n;  // |v| around 1/16
    const double a = v.norm();
    const Quat by_sin_cos = cdmp::quat_wxyz(std::cos(a), std::sin(a) / a * v.x(),
                                            std::sin(a) / a * v.y(), std::sin(a) / a * v.z());
    const Quat e = cdmp::qexp(v);
    worst_exp = std::max(worst_exp, (e.coeffs() - by_sin_cos.coeffs()).norm());
    worst_exp = std::max(worst_exp, (e.vec() - by_sin_cos.vec()).norm() / by_sin_cos.vec().norm());
  }
  CHECK(worst_log <= 4e-16);
  CHECK(worst_exp <= 4e-16);
}
