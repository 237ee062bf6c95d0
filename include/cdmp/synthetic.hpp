// Synthetic demonstrations with known ground truth: the minimum-jerk SLERP family of the paper's
// simulation (Kramberger 2016, Sec. V-A), optionally with positions, 1-D or 2-D queries.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp::synthetic {

/// Minimum-jerk time scaling s(u) = 10u^3 - 15u^4 + 6u^5 on u in [0, 1], and its first and
/// second derivatives with respect to u.
double min_jerk(double u);
double min_jerk_d1(double u);
double min_jerk_d2(double u);

/// A family of minimum-jerk SLERP movements, all from one start pose. A query s (1-D or 2-D)
/// picks the goal: the goal orientation is the start rotated (in the world frame) by s(0) about
/// `axis` and, for 2-D queries, then by s(1) about `axis2`; angles in radians. The goal position
/// is p_start + translation + position_per_query * s. Orientation moves along the shorter great
/// arc q(t) = exp(m(t/T) log(g * conj(q0))) * q0 and position along the straight line, both with
/// the minimum-jerk profile m.
struct SlerpFamily {
  Quat start = quat_identity();                       ///< common start orientation
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    ///< first rotation axis (normalized on use)
  Eigen::Vector3d axis2 = Eigen::Vector3d::UnitX();   ///< second rotation axis, 2-D queries only
  double duration = 2.0;                              ///< seconds
  double rate_hz = 1000.0;                            ///< samples per second; T = duration*rate + 1
  Eigen::Vector3d p_start = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< m, goal - start at query 0
  Eigen::Matrix<double, 3, Eigen::Dynamic> position_per_query =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2);  ///< m per unit of each query dim
};

/// The exact trajectory for query s (size 1 or 2), with analytic velocities, accelerations,
/// angular velocities and angular accelerations (world frame). Name "truth", query s.
Trajectory slerp_trajectory(const SlerpFamily& family, const Eigen::VectorXd& query,
                            const std::string& name = "truth");

}  // namespace cdmp::synthetic
