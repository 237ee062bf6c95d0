// The transformation systems of a Cartesian DMP, each written once: the acceleration that a
// rollout integrates (cdmp/rollout.hpp) and the same equation solved for the forcing term, the
// target that a fit regresses (cdmp/fit.hpp, the generalization's re-fit). Each dispatches on
// the DMP's formulation (cdmp/formulation.hpp). Inline: the rollout's step() calls them at every
// stage, and the operations are spelled here in the order that fixes the results' bits.
#pragma once

#include <Eigen/Core>

#include "cdmp/dmp.hpp"
#include "cdmp/formulation.hpp"
#include "cdmp/quaternion.hpp"

namespace cdmp {

/// dz/dt of the position system at y (m) and z = tau v (m) with forcing value f (m), per axis
/// (Ude et al. 2010): tau dz/dt = alpha_z (beta_z (g - y) - z) + f_p(x). inv_tau = 1 / tau (one
/// multiplication instead of three divisions, the same to rounding).
inline Eigen::Vector3d position_acceleration(Formulation formulation, const Eigen::Vector3d& y,
                                             const Eigen::Vector3d& z, const Eigen::Vector3d& goal,
                                             const Eigen::Vector3d& f, double inv_tau,
                                             const DmpConstants& k) {
  switch (formulation) {
    case Formulation::ude2014_quaternion:
      return (k.alpha_z * (k.beta_z * (goal - y) - z) + f) * inv_tau;
  }
  return Eigen::Vector3d::Zero();  // not reached: every formulation is a case above
}

/// The position system solved for f at a sample with position y, velocity v and acceleration a
/// (z = tau v, dz/dt = tau a): F = tau^2 a - alpha_z (beta_z (g - y) - tau v).
inline Eigen::Vector3d position_forcing_target(Formulation formulation, const Eigen::Vector3d& y,
                                               const Eigen::Vector3d& v, const Eigen::Vector3d& a,
                                               double tau, const Eigen::Vector3d& goal,
                                               const DmpConstants& k) {
  switch (formulation) {
    case Formulation::ude2014_quaternion:
      return tau * tau * a - k.alpha_z * (k.beta_z * (goal - y) - tau * v);
  }
  return Eigen::Vector3d::Zero();  // not reached
}

/// d(eta)/dt of the orientation system at q and eta = tau omega_world (rad) with forcing value
/// f_o, Kramberger et al. 2016 Eq. 1: tau d(eta)/dt = alpha_z (beta_z 2 log(g_o * conj(q)) - eta)
/// + f_o(x), the half-angle log (Eq. 8) taken the shorter way (log_difference), so that the sign
/// of g_o does not matter and |q| is not seen. inv_tau = 1 / tau.
inline Eigen::Vector3d orientation_acceleration(Formulation formulation, const Quat& q,
                                                const Eigen::Vector3d& eta, const Quat& goal,
                                                const Eigen::Vector3d& f, double inv_tau,
                                                const DmpConstants& k) {
  switch (formulation) {
    case Formulation::ude2014_quaternion: {
      const Eigen::Vector3d to_goal = 2.0 * log_difference(goal, q);
      return (k.alpha_z * (k.beta_z * to_goal - eta) + f) * inv_tau;
    }
  }
  return Eigen::Vector3d::Zero();  // not reached
}

/// Eq. 1 solved for f_o at a sample with orientation q, angular velocity omega and acceleration
/// domega (world frame; eta = tau omega): F = tau^2 domega - alpha_z (beta_z 2 log(g_o * conj(q))
/// - tau omega), the half-angle log taken the shorter way (the sign of q does not matter).
inline Eigen::Vector3d orientation_forcing_target(Formulation formulation, const Quat& q,
                                                  const Eigen::Vector3d& omega,
                                                  const Eigen::Vector3d& domega, double tau,
                                                  const Quat& goal, const DmpConstants& k) {
  switch (formulation) {
    case Formulation::ude2014_quaternion: {
      const Eigen::Vector3d to_goal = 2.0 * log_difference(goal, q);
      return tau * tau * domega - k.alpha_z * (k.beta_z * to_goal - tau * omega);
    }
  }
  return Eigen::Vector3d::Zero();  // not reached
}

}  // namespace cdmp
