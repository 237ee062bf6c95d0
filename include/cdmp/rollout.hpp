// Integrating a Cartesian DMP: an allocation-free step() for a control loop and a batch
// rollout() built on it (so both give the same numbers), with run-time overrides.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "cdmp/dmp.hpp"
#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// The integration scheme of DmpRunner::step. The phase is not integrated: x(t) is evaluated
/// exactly (Eq. 3's solution, cdmp::phase) at every stage.
enum class Integrator {
  /// The paper's scheme: explicit Euler for z and y (both updated from the old state) and the
  /// exponential map for the orientation, q <- qexp(dt/(2 tau) eta) * q (Eq. 11), eta by explicit
  /// Euler. Global error order 1: halving dt halves the error.
  euler,
  /// Classical fourth-order Runge-Kutta on (y, z) and the Runge-Kutta-Munthe-Kaas method of order
  /// 4 on (q, eta): the stages live in the chart q = qexp(sigma/2) * q_n (sigma a full-angle
  /// rotation vector) with d(sigma)/dt = dexp^-1_sigma(omega_world) truncated after the
  /// 1/12 [sigma, [sigma, omega]] term, q_{n+1} = qexp(sigma_4/2) * q_n. Global error order 4:
  /// halving dt divides the error by 16.
  rk4,
};

/// The state of a running DMP. eta = tau omega_world and z = tau v, so that the velocities are
/// z / tau and eta / tau.
struct DmpState {
  double t = 0.0;                                 ///< s since the start
  double x = 1.0;                                 ///< phase, Eq. 3
  Eigen::Vector3d p = Eigen::Vector3d::Zero();    ///< y, position, m
  Eigen::Vector3d z = Eigen::Vector3d::Zero();    ///< tau v, m
  Quat q = quat_identity();                       ///< orientation, unit
  Eigen::Vector3d eta = Eigen::Vector3d::Zero();  ///< tau omega_world, rad
};

/// Runs one DMP step by step. Constructed from a DMP, it preallocates everything; step() and
/// the accessors never allocate (checked under EIGEN_RUNTIME_NO_MALLOC in the tests).
/// After every step q is renormalized, so | |q| - 1 | stays at rounding level (<= 1e-15).
class DmpRunner {
 public:
  /// Starts at t = 0 with p = p0, z = tau v0, q = q0, eta = tau omega0_world. Throws UsageError
  /// unless tau > 0 and the weights are N x 3 for the basis' N.
  explicit DmpRunner(CartesianDmp dmp, Integrator integrator = Integrator::euler);

  /// Back to the start state.
  void reset();
  /// A new goal while running (a controller's moving target), the state kept: the goal position,
  /// and the goal orientation normalized and flipped into the start's hemisphere as
  /// apply_overrides does; the accelerations at the current state follow it. Never allocates.
  /// Throws UsageError for a position that is not finite or a quaternion of norm zero.
  void set_goal(const Eigen::Vector3d& goal_p, const Quat& goal_o);
  /// Advance the state by dt > 0 seconds (not checked here: the caller owns the loop).
  void step(double dt);

  const DmpState& state() const { return state_; }
  const CartesianDmp& dmp() const { return dmp_; }
  Integrator integrator() const { return integrator_; }
  /// Linear acceleration dv/dt = (dz/dt) / tau at the current state, m/s^2.
  Eigen::Vector3d acceleration() const { return zdot_ / dmp_.tau; }
  /// Angular acceleration d(omega_world)/dt = (d eta/dt) / tau at the current state, rad/s^2.
  Eigen::Vector3d angular_acceleration_world() const { return etadot_ / dmp_.tau; }

 private:
  // The right-hand sides dz/dt and d(eta)/dt at phase x for position p, z, orientation q, eta.
  void accelerations(double x, const Eigen::Vector3d& p, const Eigen::Vector3d& z, const Quat& q,
                     const Eigen::Vector3d& eta, Eigen::Vector3d& zdot, Eigen::Vector3d& etadot);
  // Slopes of one Runge-Kutta stage: dy/dt, dz/dt, d(sigma)/dt, d(eta)/dt.
  struct Slopes {
    Eigen::Vector3d p, z, sigma, eta;
  };
  Slopes stage(double t, double h, const Slopes& previous);
  void step_euler(double dt);
  void step_rk4(double dt);

  CartesianDmp dmp_;
  Integrator integrator_;
  DmpState state_;
  Eigen::Vector3d zdot_ = Eigen::Vector3d::Zero();    // dz/dt at state_
  Eigen::Vector3d etadot_ = Eigen::Vector3d::Zero();  // d(eta)/dt at state_
  // (N x 6) w^p and w^o side by side, row-major: the 6 weights of a kernel are adjacent, so
  // Eq. 4 for both forcing terms is one pass over the active kernels.
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> weights_;
  Eigen::VectorXd psi_;           // (N) kernel scratch (Basis::active_kernels)
  Eigen::Index kernel_hint_ = 0;  // where the search for the phase starts (Basis::active_kernels)
};

/// Changes applied to a copy of a DMP before it runs. A new goal orientation is flipped into the
/// hemisphere of the (new or old) start, and so is the old goal when only the start changes; the
/// dynamics use qlog_short, so the motion takes the shorter way either way, the flip only keeps
/// stored and printed goals consistent.
struct Overrides {
  std::optional<Eigen::Vector3d> goal_p;  ///< m
  std::optional<Quat> goal_o;             ///< normalized on use
  std::optional<Eigen::Vector3d> p0;      ///< m
  std::optional<Quat> q0;                 ///< normalized on use
  std::optional<double> tau;              ///< s, > 0: stretches the motion in time
};

/// The DMP with the overrides applied. A new start or goal orientation multiplies the
/// orientation weights by the formulation's spatial scaling (orientation_forcing_scale,
/// cdmp/transformation.hpp: none in the default formulation, per axis in koutras2019), so the
/// result's weights belong to its own start and goal. Throws UsageError for tau <= 0, a
/// non-finite value or a quaternion of norm zero.
CartesianDmp apply_overrides(const CartesianDmp& dmp, const Overrides& overrides);

/// When a run stops after tau (RunOptions::until_converged).
struct ConvergenceOptions {
  double position_tol = 1e-6;          ///< |g - p|, m
  double orientation_tol = 1e-6;       ///< distance(q, g_o) (Eq. 9), rad
  double velocity_tol = 1e-6;          ///< |v|, m/s
  double angular_velocity_tol = 1e-6;  ///< |omega_world|, rad/s
  double max_time_factor = 10.0;       ///< stop at max_time_factor * tau even if not converged
};

struct RunOptions {
  double dt = 0.001;  ///< s, > 0; the last step is shortened to end exactly at end_time
  Integrator integrator = Integrator::euler;
  std::optional<double> end_time;  ///< s, > 0; default tau (after overrides)
  /// Keep stepping past end_time (by dt) until every tolerance of `convergence` holds, or until
  /// max_time_factor * tau.
  bool until_converged = false;
  ConvergenceOptions convergence;
};

/// Integrate the DMP (after `overrides`) from t = 0: samples at t = 0, dt, 2 dt, ..., end_time,
/// then beyond when until_converged (end_time + dt, end_time + 2 dt, ...). The time stamps are
/// exactly k dt (computed, not accumulated) and end_time for the last, shortened step; the state
/// itself is advanced by the steps of step_towards. Output: name and query of the DMP, ts, ps, qs
/// (unit to 1e-12), vs = z / tau, as, omegas_world = eta / tau, domegas_world, all from a
/// DmpRunner, so the numbers equal a loop over DmpRunner::step. Throws UsageError for dt <= 0 or
/// end_time <= 0.
Trajectory rollout(const CartesianDmp& dmp, const RunOptions& options,
                   const Overrides& overrides = {});

/// The step rollout() takes from time t towards `end` at steps of dt: dt, or the shorter last
/// step that ends exactly at `end`; 0 once `end` is reached (what is left below 1e-9 dt, or below
/// four times the rounding that end / dt additions can accumulate, is rounding from accumulating
/// t). For loops that must sample a run as rollout() does.
double step_towards(double t, double end, double dt);

}  // namespace cdmp
