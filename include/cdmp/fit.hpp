// Learning a Cartesian DMP from one demonstration (README; man/cdmp-fit.1), and the pieces of it
// that the generalization (Sec. IV, Eq. 22) reuses over the samples of several demonstrations.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "cdmp/dmp.hpp"
#include "cdmp/smoothing.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// The fewest samples fit() takes (a DataError below).
inline constexpr Eigen::Index kMinFitSamples = 4;

/// How N is chosen for a demo when it is not given (the tools' --basis auto): the smallest N
/// from `smallest` upwards whose fit, run again (reproduction_error), reproduces the demo as
/// prepared (smoothed when it was smoothed: the fit should follow the movement, not its noise)
/// within both RMS tolerances. N = smallest, 2 smallest, 4 smallest, ... until one is within
/// them, then bisected down towards the last that was not, to 10 %; at most min(largest, T / 2)
/// (T samples), taken when none is within them.
struct BasisSearch {
  double tolerance_rad = 0.0035;  ///< RMS orientation error (Eq. 9), rad (0.2 degree)
  double tolerance_m = 0.0005;    ///< RMS position error, m
  int smallest = 50;              ///< so that nothing fits with fewer kernels than N = 50 did
  int largest = 2000;
};

/// How a demonstration becomes a DMP.
struct FitOptions {
  int n_basis = 50;                               ///< N, kernels of Eq. 5, >= 2 (unless searched)
  std::optional<BasisSearch> basis_search;        ///< set: N chosen per demo, n_basis unused
  Formulation formulation = kDefaultFormulation;  ///< the transformation systems fitted
  DmpConstants constants;
  /// Ridge (Tikhonov) regularization, dimensionless, >= 0. The normal equations
  /// (X^T S X + lambda I) w = X^T S F are solved with lambda = ridge * trace(X^T S X) / N, i.e.
  /// relative to the mean diagonal of the (per-sample weighted) normal matrix, so the same value
  /// means the same for any sample count, weighting or duration. 0 = plain least squares.
  double ridge = 0.0;
  /// Applied to the poses whose derivatives are estimated (see prepare_demo); its own default
  /// (enabled, sigma 0.05 s, degree 2) is the one that suits the Franka recordings.
  SmoothingOptions smoothing;
  /// Use the derivatives stored in the demonstration when it has them; false: always estimate.
  bool use_recorded_derivatives = true;
};

/// The demonstration ready for fitting: orientations made sign-continuous, and vs, as,
/// omegas_world and domegas_world all present. Position and orientation are treated separately:
/// when the demo records both of their derivatives (vs and as; omegas_world and domegas_world) and
/// use_recorded_derivatives is set, those are kept and the poses left as recorded; otherwise the
/// poses are smoothed (smooth_positions / smooth_orientations, if options.smoothing.enabled) and
/// the derivatives estimated from them (first_derivative, second_derivative,
/// angular_derivatives); the velocity at an end the smoothing found at rest is zero
/// (SmoothingChoice). Start and goal are the recorded ones, or where the smoothing found a rest
/// end the smoothed pose there (the rest pose with the noise averaged out). Throws DataError
/// (place: the demo's name) for fewer than 4 samples or mismatched member sizes.
Trajectory prepare_demo(const Trajectory& demo, const FitOptions& options);

/// Phases of samples at ts (Eq. 20): x_j = exp(-alpha_x (t_j - t_1) / tau), (T).
Eigen::VectorXd sample_phases(const Eigen::VectorXd& ts, double tau, double alpha_x);

/// Position forcing targets (T x 3): the position transformation system solved for f at every
/// sample (position_forcing_target, cdmp/transformation.hpp; in the default formulation
/// F_j = tau^2 a_j - alpha_z (beta_z (g - y_j) - tau v_j)). `demo` must have vs and as
/// (prepare_demo).
MatrixX3 position_forcing_targets(const Trajectory& demo, double tau, const Eigen::Vector3d& goal_p,
                                  const DmpConstants& constants,
                                  Formulation formulation = kDefaultFormulation);

/// Orientation forcing targets (T x 3): the orientation system solved for f_o at every sample
/// (orientation_forcing_target; in the default formulation Eq. 1 with eta = tau omega_world,
/// F_j = tau^2 domega_j - alpha_z (beta_z 2 qlog_short(g_o * conj(q_j)) - tau omega_j), the
/// half-angle log of Eq. 8 taken the shorter way, so the sign of g_o does not matter). `demo` must
/// have omegas_world and domegas_world (prepare_demo).
MatrixX3 orientation_forcing_targets(const Trajectory& demo, double tau, const Quat& goal_o,
                                     const DmpConstants& constants,
                                     Formulation formulation = kDefaultFormulation);

/// Weighted (ridge) least squares for RBF weights (N x 3): minimizes
/// sum_j s_j |X_j w - F_j|^2 + lambda |w|^2, X_j the regressor row of Eq. 25 at phase x_j
/// (Basis::regressors), s_j = sample_weights(j) >= 0, lambda as FitOptions::ridge documents.
/// Eq. 22 stacks the samples of several demos into one such problem. Cost O(T N_active^2 + T N
/// + N^3) with N_active the kernels non-negligible at a phase (the normal matrix is banded).
/// phases (T), targets (T x 3), sample_weights (T). Throws UsageError for mismatched sizes or
/// negative weights, NumericalError when the normal matrix is singular (too few samples for N
/// kernels: use a ridge > 0).
MatrixX3 solve_weights(const Eigen::VectorXd& phases, const MatrixX3& targets,
                       const Eigen::VectorXd& sample_weights, const Basis& basis, double ridge);

/// The orientation weights (N x 3) of `dmp` (its formulation, tau, goal_o, constants and basis;
/// not its weights) fitted to orientations sampled on a grid the caller states is uniform, as
/// fit() fits a demonstration whose derivatives it estimates, without smoothing: angular
/// velocity and acceleration by the stencils of angular_derivatives with their weights from the
/// nominal grid (UniformAngularStencils), the forcing targets of the orientation system
/// (orientation_forcing_target), the least squares of solve_weights with every s_j = 1. ts (>= 4
/// time stamps) are the samples' times, steps of dt up to rounding; the phases come from ts
/// (Eq. 20), the stencils from dt. qs holds the first 1 to ts.size() samples; the ones after it
/// are at rest at qs.back() (a movement held at its end). One sample at a time: no T x 3 matrix is
/// made. Throws UsageError for bad sizes, dt or ridge, NumericalError when the problem is singular.
MatrixX3 fit_orientation(const CartesianDmp& dmp, const Eigen::VectorXd& ts,
                         const std::vector<Quat>& qs, double dt, double ridge);

/// Residuals of the forcing-term fit, |X_j w - F_j| over the samples, in the units of F (m for
/// position, rad for orientation: tau^2 times an acceleration).
struct FitReport {
  double rms_position = 0.0;
  double max_position = 0.0;
  double rms_orientation = 0.0;
  double max_orientation = 0.0;
};

/// RMS and max of |X_j w - F_j| (targets T x 3, weights N x 3).
void forcing_residuals(const Eigen::VectorXd& phases, const MatrixX3& targets,
                       const MatrixX3& weights, const Basis& basis, double& rms, double& max);

/// What a fit used, as opposed to what was asked: recorded derivatives only where the demo had
/// them (and FitOptions::use_recorded_derivatives allowed them), the smoothing actually applied
/// (SmoothingChoice: sigma 0 for a part whose derivatives were recorded or not smoothed), N.
struct FitRecord {
  bool recorded_position = false;     ///< vs and as taken from the demo
  bool recorded_orientation = false;  ///< omegas_world and domegas_world taken from the demo
  SmoothingChoice smoothing;
  int n_basis = 0;
};

/// How far a DMP's own path is from sampled poses: the DMP run with RK4 from t = 0 in steps of
/// about tau / max(500, 10 N) (at least one per sample interval) that land on every t_j - t_0 (ts
/// from the demo), compared at each sample.
struct Reproduction {
  double rms_position = 0.0;  ///< m
  double max_position = 0.0;
  double rms_orientation = 0.0;  ///< rad, Eq. 9
  double max_orientation = 0.0;
};

/// The Reproduction of poses ps (T x 3), qs (T) sampled at ts (T) by `dmp`.
Reproduction reproduction_error(const CartesianDmp& dmp, const Eigen::VectorXd& ts,
                                const MatrixX3& ps, const std::vector<Quat>& qs);

/// Fit a DMP to one demonstration: prepare_demo, N = n_basis or chosen (basis_search), g = last
/// sample, tau = t_T - t_1 (Eq. 27), p0, q0 = first sample, v0, omega0_world = first sample's
/// (estimated or recorded) velocities, goal_o sign-continuous with the trajectory, weights by
/// solve_weights with all s_j = 1 over the forcing targets. Name and query are copied. Writes the
/// residuals to `report` if given. Writes what it used to `record` if given. Throws UsageError for
/// bad options, DataError for a bad demo.
CartesianDmp fit(const Trajectory& demo, const FitOptions& options, FitReport* report = nullptr,
                 FitRecord* record = nullptr);

/// The N fit() uses for this demo: options.n_basis, or BasisSearch's choice. A database whose
/// demos are pooled (Eq. 22) takes the largest over its demos. Throws like fit().
int choose_basis(const Trajectory& demo, const FitOptions& options);

}  // namespace cdmp
