// Smoothing of noisy recorded poses before they are differentiated: positions on the time grid,
// orientations on the manifold, start and goal kept as recorded.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// Local weighted polynomial regression in time (a Savitzky-Golay filter that also works on
/// non-uniform time stamps): the smoothed value at t_j is the value at t_j of the polynomial of
/// degree `degree` fitted by least squares to the samples with |t_k - t_j| <= 3 sigma (1 + 1e-9),
/// so that a sample exactly 3 sigma away on an even grid counts whichever way the time stamps
/// round, weighted by exp(-(t_k - t_j)^2 / (2 sigma^2)), sigma = `bandwidth_s`. On an evenly
/// spaced grid (every t_j within 1e-10 sigma of it) the interior samples share one row of weights
/// computed on the exact grid. Near the ends the window is one-sided
/// (no padding, no mirror). Afterwards the first and last samples are moved back onto the recorded
/// ones by a correction that fades out smoothly over 3 sigma, so that start and goal (Eq. 27) stay
/// the recorded ones.
///
/// The defaults suit the Franka RoboTasks recordings (1000 samples at a nominal 60 Hz, orientation
/// stair-stepped by a zero-order hold in 8-18 % of the samples): sigma = 0.05 s is three nominal
/// sample periods, enough to average out a held sample in the estimated angular velocity while
/// keeping the movement's shape. Measured on the 36 demos (fit with N = 50, rerun, compared with
/// the recording; tests/unit/test_accuracy.cpp): worst RMS 0.39 degree and 0.071 mm. The
/// least-squares fit averages the noisy forcing targets too, so those RMS figures barely change
/// without smoothing (the N = 50 basis is what limits them: N = 100 gives 0.17 degree); the
/// smoothing is what makes the estimated start velocities (v0, omega0_world) and the forcing
/// targets themselves meaningful. On a movement whose shape changes on a time scale T_s, the bias
/// of the degree-2 filter is of order (sigma / T_s)^4.
struct SmoothingOptions {
  bool enabled = true;        ///< false: poses pass unchanged (fit.hpp: no smoothing at all)
  double bandwidth_s = 0.05;  ///< sigma of the Gaussian weights in time, seconds, > 0
  int degree = 2;             ///< degree of the local polynomial, 0..4
};

/// Smoothed positions ps (T x 3) sampled at ts (T, strictly increasing); ends kept. A window
/// holding fewer than degree + 1 samples is widened to the nearest degree + 1 samples.
/// Throws UsageError for a bandwidth <= 0 or a degree outside 0..4, DataError for mismatched
/// sizes or T < 2. With options.enabled == false returns ps.
MatrixX3 smooth_positions(const Eigen::VectorXd& ts, const MatrixX3& ps,
                          const SmoothingOptions& options);

/// Smoothed orientations on S^3, same filter as smooth_positions: for each sample j the samples of
/// its window are mapped to full-angle rotation vectors r_k = 2 qlog_short(q_k * conj(q_j)) in the
/// chart at q_j, r is smoothed as above and mapped back, q_hat_j = from_rotation_vector(r_hat_j) *
/// q_j. The window must span less than pi of rotation. The output is unit (normalized), sign-
/// continuous with the input (each output has the sign of its input sample), and the first and
/// last orientations are the recorded ones.
std::vector<Quat> smooth_orientations(const Eigen::VectorXd& ts, const std::vector<Quat>& qs,
                                      const SmoothingOptions& options);

/// The trajectory with ps and qs smoothed as above; the derivative members are dropped (they
/// would no longer match the poses). Name, query and ts are kept.
Trajectory smooth_poses(const Trajectory& traj, const SmoothingOptions& options);

}  // namespace cdmp
