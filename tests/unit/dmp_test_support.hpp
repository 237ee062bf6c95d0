// Helpers shared by the DMP tests: an analytic test movement with exact derivatives, and error
// measures between trajectories sampled at the same instants.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp::test {

/// A smooth movement with closed-form derivatives, sampled at ts. Orientation
/// q(t) = A(t) * B(t) * q_c with A a rotation by alpha(t) about n1 and B by beta(t) about n2, so
/// that omega_world = alpha' n1 + beta' R_A n2 and
/// domega_world = alpha'' n1 + beta'' R_A n2 + alpha' beta' n1 x (R_A n2) (the two rotations do
/// not commute, so this exercises more than a fixed axis). Position: p = (sin t, cos 2t, t^3/3).
inline Trajectory analytic_movement(const Eigen::VectorXd& ts) {
  const Eigen::Vector3d n1 = Eigen::Vector3d(1.0, 2.0, 2.0).normalized();
  const Eigen::Vector3d n2 = Eigen::Vector3d(2.0, -2.0, 1.0).normalized();
  const Quat qc = quat_wxyz(0.8, 0.2, -0.4, 0.4).normalized();
  const auto count = ts.size();
  Trajectory traj;
  traj.name = "analytic";
  traj.ts = ts;
  traj.ps.resize(count, 3);
  MatrixX3 vs(count, 3), as(count, 3), omegas(count, 3), domegas(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const double t = ts(j);
    traj.ps.row(j) << std::sin(t), std::cos(2.0 * t), t * t * t / 3.0;
    vs.row(j) << std::cos(t), -2.0 * std::sin(2.0 * t), t * t;
    as.row(j) << -std::sin(t), -4.0 * std::cos(2.0 * t), 2.0 * t;
    // alpha = 0.7 sin(1.3 t), beta = 0.5 t + 0.3 t^2
    const double alpha = 0.7 * std::sin(1.3 * t);
    const double dalpha = 0.91 * std::cos(1.3 * t);
    const double ddalpha = -1.183 * std::sin(1.3 * t);
    const double beta = 0.5 * t + 0.3 * t * t;
    const double dbeta = 0.5 + 0.6 * t;
    const double ddbeta = 0.6;
    const Quat a = from_rotation_vector(alpha * n1);
    const Quat b = from_rotation_vector(beta * n2);
    traj.qs.push_back(qmul(qmul(a, b), qc));
    const Eigen::Vector3d ra_n2 = a.toRotationMatrix() * n2;
    omegas.row(j) = (dalpha * n1 + dbeta * ra_n2).transpose();
    domegas.row(j) = (ddalpha * n1 + ddbeta * ra_n2 + dalpha * dbeta * n1.cross(ra_n2)).transpose();
  }
  traj.vs = vs;
  traj.as = as;
  traj.omegas_world = omegas;
  traj.domegas_world = domegas;
  return traj;
}

/// Largest row norm of a - b.
inline double max_row_error(const MatrixX3& a, const MatrixX3& b) {
  return (a - b).rowwise().norm().maxCoeff();
}

/// Largest orientation distance (Eq. 9) between samples of equal index.
inline double max_orientation_error(const std::vector<Quat>& a, const std::vector<Quat>& b) {
  double worst = 0.0;
  for (std::size_t j = 0; j < std::min(a.size(), b.size()); ++j) {
    worst = std::max(worst, distance(a[j], b[j]));
  }
  return worst;
}

/// Largest | |q| - 1 |.
inline double max_norm_defect(const std::vector<Quat>& qs) {
  double worst = 0.0;
  for (const Quat& q : qs) worst = std::max(worst, std::abs(q.norm() - 1.0));
  return worst;
}

/// Time stamps over [t0, t1] with `count` samples, jittered: each inner step is the uniform one
/// times a factor alternating between 0.7 and 1.3 (then rescaled), so neighbouring steps differ
/// by a fixed ratio at every resolution: a three-point second derivative would be first order.
inline Eigen::VectorXd jittered_grid(double t0, double t1, Eigen::Index count) {
  std::vector<double> ts(static_cast<std::size_t>(count), 0.0);
  double total = 0.0;
  for (std::size_t k = 1; k < ts.size(); ++k) {
    total += (k % 2 == 1) ? 0.7 : 1.3;
    ts[k] = total;
  }
  for (double& t : ts) t = t0 + (t1 - t0) * t / total;
  ts.back() = t1;
  return Eigen::Map<const Eigen::VectorXd>(ts.data(), count);
}

}  // namespace cdmp::test
