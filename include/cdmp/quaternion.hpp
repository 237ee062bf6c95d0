// Unit quaternions on Eigen, with the paper's log and exp.
//
// Invariant: a `Quat` that stands for an orientation has unit norm, and q and -q are the same
// orientation (the double cover of SO(3)). Eigen's constructor takes (w, x, y, z) but stores
// (x, y, z, w); never index the coefficients by position, use the named helpers below.
//
// Two different "logs" exist and the names say which:
//   qlog / qexp           the paper's half-angle maps (Kramberger 2016, Eqs. 8 and 10):
//                         q = (cos(theta/2), sin(theta/2) n)  <->  v = (theta/2) n.
//   rotation_vector /     the full-angle maps: r = theta n.
//   from_rotation_vector
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace cdmp {

using Quat = Eigen::Quaterniond;

/// Build from components given as (w, x, y, z). Does not normalize.
inline Quat quat_wxyz(double w, double x, double y, double z) { return Quat(w, x, y, z); }
/// Build from components given as (x, y, z, w), as robosuite/robomimic store them. Does not
/// normalize.
inline Quat quat_xyzw(double x, double y, double z, double w) { return Quat(w, x, y, z); }
/// Build from a 4-vector holding (w, x, y, z).
inline Quat quat_from_wxyz(const Eigen::Vector4d& wxyz) {
  return Quat(wxyz(0), wxyz(1), wxyz(2), wxyz(3));
}
/// The components as a 4-vector in (w, x, y, z) order.
inline Eigen::Vector4d to_wxyz(const Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }
/// The identity rotation (1, 0, 0, 0).
inline Quat quat_identity() { return Quat(1.0, 0.0, 0.0, 0.0); }

/// Composition of two orientations: the Hamilton product q1 * q2 (Kramberger 2016, Eq. 7),
/// renormalized so that |q| stays 1 to rounding however long a chain of products runs (the plain
/// product drifts by about 5e-17 per step, 5e-12 after 1e5 steps). For the raw product of
/// arbitrary quaternions use Eigen's operator*.
inline Quat qmul(const Quat& q1, const Quat& q2) { return (q1 * q2).normalized(); }
/// Conjugate (v, u) -> (v, -u); the inverse of a unit quaternion.
inline Quat qconj(const Quat& q) { return q.conjugate(); }
/// Four-dimensional dot product <q1, q2>; its sign tells the hemisphere.
inline double qdot(const Quat& q1, const Quat& q2) { return q1.coeffs().dot(q2.coeffs()); }

/// The paper's quaternion log, half angle (Eq. 8): for q = (cos a, sin a n) returns a n with
/// a = atan2(|u|, w) in [0, pi]. Computed with atan2 (near identity, |u| < w / 8, by the series
/// of atan, equal to rounding), so it is exact near identity and never NaN for |w| slightly
/// above 1. log(identity) = 0; log(-1) = 0 as Eq. 8 states. Does not fold the
/// sign: use qlog_short where a difference of orientations is formed.
Eigen::Vector3d qlog(const Quat& q);

/// The half-angle log of the representative of +-q with w >= 0, so |result| <= pi/2: the
/// shorter way round, as every orientation difference needs (Eqs. 1, 9, 19).
Eigen::Vector3d qlog_short(const Quat& q);

/// The paper's quaternion exp, half angle (Eq. 10): v -> (cos|v|, sin|v| v/|v|). exp(0) is the
/// identity (Eq. 10 misprints 0). The result has unit norm to rounding.
Quat qexp(const Eigen::Vector3d& v);

/// Full-angle rotation vector theta n of the orientation q (shorter way, |r| <= pi):
/// r = 2 qlog_short(q).
Eigen::Vector3d rotation_vector(const Quat& q);
/// Inverse of rotation_vector: the unit quaternion of the rotation r, qexp(r / 2).
Quat from_rotation_vector(const Eigen::Vector3d& r);

/// The orientation difference of Eq. 19 and Eq. 1: qlog_short(q2 * conj(q1)) (half angle).
Eigen::Vector3d log_difference(const Quat& q2, const Quat& q1);

/// Distance on SO(3) (Eq. 9): d(q1, q2) = 2 |qlog_short(q2 * conj(q1))|, the rotation angle in
/// [0, pi] taking the shorter way. Symmetric and invariant to the sign of either argument; Eq. 9's
/// special case 2 pi for q2 * conj(q1) = -1 is the same orientation here and gives 0.
double distance(const Quat& q1, const Quat& q2);

/// Spherical linear interpolation along the shorter arc: slerp(q0, q1, 0) = q0,
/// slerp(q0, q1, 1) = +-q1 (the sign that lies in q0's hemisphere).
Quat slerp(const Quat& q0, const Quat& q1, double t);

/// Flip q_j to -q_j wherever it points away from q_{j-1} (<q_j, q_{j-1}> < 0), so that a
/// trajectory is continuous in S^3. The first element keeps its sign.
void make_sign_continuous(std::vector<Quat>& qs);

/// True when | |q| - 1 | <= tol.
bool is_unit(const Quat& q, double tol);

}  // namespace cdmp
