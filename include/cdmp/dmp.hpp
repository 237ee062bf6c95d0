// Cartesian-space DMPs: the phase system, the Gaussian basis, the position transformation system
// (per axis, Ude et al. 2010) and the unit-quaternion orientation system (Kramberger et al. 2016,
// Eqs. 1-5, after Ude et al. 2014), fitted to a demonstration (cdmp/fit.hpp) and integrated on
// S^3 (Eq. 11, cdmp/rollout.hpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cdmp/basis.hpp"
#include "cdmp/formulation.hpp"
#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// Constants of the transformation and phase systems; defaults are the JSI group's.
struct DmpConstants {
  double alpha_z = 48.0;  ///< Eqs. 1 and position: damping
  double beta_z = 12.0;   ///< alpha_z / 4: critical damping
  double alpha_x = 2.0;   ///< Eq. 3: phase decay
};

/// The phase x(t) = exp(-alpha_x t / tau), the solution of Eq. 3 with x(0) = 1 (also Eq. 20).
/// t is measured from the start of the movement.
double phase(double t, double tau, double alpha_x);

/// A Cartesian DMP. In the default formulation (cdmp/formulation.hpp), position per axis:
/// tau dz/dt = alpha_z (beta_z (g - y) - z) + f_p(x), tau dy/dt = z. Orientation (Eqs. 1, 2):
/// tau d(eta)/dt = alpha_z (beta_z 2 log(g_o * conj(q)) - eta) + f_o(x), tau dq/dt = 1/2 eta * q,
/// with eta = tau omega_world and the half-angle log taken the shorter way (qlog_short), so the
/// sign of g_o does not change the motion.
/// Forcing terms f(x) = sum_i w_i psi_i(x) x / sum_i psi_i(x) (Eq. 4, D_o = I).
struct CartesianDmp {
  std::string name;       ///< the demo it was fitted to, or the query it was generalized for
  Eigen::VectorXd query;  ///< the task parameters of that demo or query (may be empty)
  /// The transformation systems (cdmp/transformation.hpp); the ones above are the default's.
  Formulation formulation = kDefaultFormulation;
  DmpConstants constants;
  Basis basis;
  double tau = 1.0;                                  ///< Eq. 27: t_T - t_1, seconds
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();      ///< start position, m
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();      ///< start velocity, m/s (z(0) = tau v0)
  Eigen::Vector3d goal_p = Eigen::Vector3d::Zero();  ///< Eq. 27: g^p, m
  Quat q0 = quat_identity();                         ///< start orientation
  /// Start angular velocity, rad/s, world frame (eta(0) = tau omega0_world).
  Eigen::Vector3d omega0_world = Eigen::Vector3d::Zero();
  /// Eq. 27: g^o. A fitted DMP stores the last sample of the sign-continuous demonstration; an
  /// overridden goal is flipped into the start's hemisphere (cdmp/rollout.hpp).
  Quat goal_o = quat_identity();
  MatrixX3 weights_p;  ///< (N x 3) w^p
  MatrixX3 weights_o;  ///< (N x 3) w^o
};

}  // namespace cdmp
