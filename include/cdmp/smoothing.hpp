// Smoothing of noisy recorded poses before they are differentiated: positions on the time grid,
// orientations on the manifold, start and goal kept as recorded.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// Local weighted polynomial regression in time (a Savitzky-Golay filter that also works on
/// non-uniform time stamps): the smoothed value at t_j is the value at t_j of the polynomial of
/// degree `degree` fitted by least squares to the samples with |t_k - t_j| <= 3 sigma (1 + 1e-9),
/// so that a sample exactly 3 sigma away on an even grid counts whichever way the time stamps
/// round, weighted by the triweight kernel (1 - ((t_k - t_j) / (3 sigma))^2)^3, whose standard
/// deviation is sigma and which falls to zero at the window's edge with zero slope (a truncated
/// Gaussian, used before, made the smoothed curve jump as samples entered the window). On an
/// evenly spaced grid (every t_j within 1e-10 sigma of it) the interior samples share one row of
/// weights computed on the exact grid.
///
/// The ends: an end at rest (the slope at the end of the least-squares quadratic over the
/// samples within 3 sigma of it within 3 standard errors of zero for the estimated noise,
/// noise_level) is mirrored, y(t_0 - s) = y(t_0 + s): its samples get full windows (the shared
/// row on an even grid), the smoothed curve has zero slope there, so that no motion is invented
/// at the start or goal of a rest-to-rest recording, and its end value is the smoothed one (the
/// rest pose with its noise averaged out, not the last noisy sample). At a moving end the window
/// is one-sided (no padding), and the first or last sample is moved back onto the recorded one
/// by a correction that fades out over 3 sigma as (1 - s^2)^3 (no slope added at the end).
///
/// `automatic` (the tools' default, --smooth auto) chooses sigma per recording, separately for
/// positions and orientations (choose_smoothing): the noise is estimated from order-4
/// differences (noise_level) and sigma minimizes Mallows' C_p, the unbiased estimate of the
/// smoother's mean squared error (choose_bandwidth). A clean recording gets sigma = 0 (none) or
/// one too small to matter.
struct SmoothingOptions {
  bool enabled = true;        ///< false: poses pass unchanged (fit.hpp: no smoothing at all)
  bool automatic = false;     ///< true: sigma chosen from the data, bandwidth_s unused
  double bandwidth_s = 0.05;  ///< sigma of the Gaussian weights in time, seconds, > 0
  int degree = 2;             ///< degree of the local polynomial, 0..4
};

/// What the smoothing of one recording uses: sigma for positions and for orientations (seconds,
/// 0 = none), and the noise estimates (noise_level: m; rad) the choice and the rest test use.
struct SmoothingChoice {
  double position_s = 0.0;
  double orientation_s = 0.0;
  double noise_position = 0.0;
  double noise_orientation = 0.0;
  /// Whether the start and the end (in that order) are at rest, as the smoothing found them:
  /// the smoothed curve has zero slope there. Both false where nothing was smoothed.
  std::array<bool, 2> position_rest{false, false};
  std::array<bool, 2> orientation_rest{false, false};
};

/// The standard deviation of white noise on ys (T x 3) sampled at ts, pooled over the axes: the
/// root mean square of the order-4 differences e_j = sum_k w_k y_{j+k} / |w| (w the weights of
/// stencil_weights on the actual stamps, so any grid works), which a cubic does not change
/// (Rice, Ann. Stat. 12, 1984; Hall, Kay and Titterington, Biometrika 77, 1990). 0 for T < 5.
double noise_level(const Eigen::VectorXd& ts, const MatrixX3& ys);

/// The same for orientations, on the curve u_j = sum_{i <= j} 2 qlog_short(q_i * conj(q_{i-1}))
/// of their world-frame steps (rad).
double noise_level(const Eigen::VectorXd& ts, const std::vector<Quat>& qs);

/// The sigma (s, 0 = no smoothing) that minimizes Mallows' C_p (Technometrics 15, 1973),
/// |y - L y|^2 + 2 noise^2 tr(L) - n noise^2, over sigma = 0 and a geometric series (ratio
/// sqrt 2) from half the median step to a sixth of the duration, tried upwards until C_p has
/// risen twice. On an uneven grid (not evenly_spaced: a clock's jitter, dropped samples), where
/// every sample has a row of its own, the series stops at 200 median steps / 3, a window of 200
/// steps either side, so that the cost stays O(T) per candidate; C_p's minimum may lie beyond it
/// for a slow, smooth movement, whose fit that window already leaves within its tolerance. tr(L)
/// counts each sample's weight on itself (not on its reflection). A noise at most 1e-7 of the
/// movement's range (the largest over the axes) or of the largest |y| (the rounding of the
/// stored numbers, float32's included) is none: 0. (choose_smoothing measures the orientations'
/// rounding against 2 rad, the full angle of a unit quaternion's largest component.)
double choose_bandwidth(const Eigen::VectorXd& ts, const MatrixX3& ys, double noise, int degree);

/// The sigmas smooth_positions and smooth_orientations use for this recording under `options`
/// (both bandwidth_s unless automatic; both 0 when not enabled), and the noise estimates.
SmoothingChoice choose_smoothing(const Eigen::VectorXd& ts, const MatrixX3& ps,
                                 const std::vector<Quat>& qs, const SmoothingOptions& options);

/// Smoothed positions ps (T x 3) sampled at ts (T, strictly increasing); ends as above. A window
/// holding fewer than degree + 1 samples is widened to the nearest degree + 1 samples. With
/// options.automatic, sigma is choose_bandwidth's (0: ps returned).
/// Throws UsageError for a bandwidth <= 0 or a degree outside 0..4, DataError for mismatched
/// sizes or T < 2. With options.enabled == false returns ps.
MatrixX3 smooth_positions(const Eigen::VectorXd& ts, const MatrixX3& ps,
                          const SmoothingOptions& options);

/// Smoothed orientations on S^3, same filter as smooth_positions, in local charts: the samples of
/// a window are mapped to full-angle rotation vectors a_k = 2 qlog_short(q_k * conj(q_c)) in the
/// chart at a sample q_c, a is smoothed as above and mapped back, from_rotation_vector(a_hat_j) *
/// q_c. On an even grid with a shared row of half width h >= 4 the samples are cut into blocks
/// of at most 3 h, each smoothed in the chart at its middle sample with the third-order term by
/// which that chart differs from each sample's own added (Baker-Campbell-Hausdorff, derived in
/// smoothing.cpp; left out, it would be up to |b| sum_k |w_k| |a_k - abar|^2 / 12, b the rotation
/// from the chart's centre to q_j over at most 1.75 h + 1 samples, abar the window's weighted
/// mean), and across each boundary the result passes from one block's chart to the next one's by
/// a quintic smoothstep over h / 2 samples: O(T) logs whatever the window. On an uneven grid (or
/// h < 4) each sample has its own chart. The window must span less than pi of rotation.
/// The output is unit (normalized), sign- continuous with the input (each output has the sign of
/// its input sample), and the ends are as for positions (mirrored in the chart of each sample:
/// q_{-k} = q_k).
std::vector<Quat> smooth_orientations(const Eigen::VectorXd& ts, const std::vector<Quat>& qs,
                                      const SmoothingOptions& options);

/// smooth_positions and smooth_orientations at the sigmas and with the ends of `choice` (what
/// choose_smoothing returned for this recording and options with this degree): the same result,
/// without estimating the noise and testing the ends again. A sigma of 0 returns the input.
MatrixX3 smooth_positions(const Eigen::VectorXd& ts, const MatrixX3& ps,
                          const SmoothingChoice& choice, int degree);
std::vector<Quat> smooth_orientations(const Eigen::VectorXd& ts, const std::vector<Quat>& qs,
                                      const SmoothingChoice& choice, int degree);

namespace detail {
/// Mallows' C_p of smoothing ys at sigma, the quantity choose_bandwidth minimizes: by the even
/// periodic extension's autocorrelation where both ends are at rest on an even grid
/// (smoothing.cpp), or (`direct`, and wherever that does not apply) by smoothing ys; `periodic` (if
/// given) says which was used. For tests that compare the two.
double mallows_cp(const Eigen::VectorXd& ts, const MatrixX3& ys, double noise, double sigma,
                  int degree, bool direct, bool* periodic = nullptr);
/// smooth_orientations with a chart per block of at most `block` samples (block 1: each sample in
/// its own chart; 0: the default above). For tests that compare the two.
std::vector<Quat> smooth_orientations_in_charts(const Eigen::VectorXd& ts,
                                                const std::vector<Quat>& qs,
                                                const SmoothingOptions& options,
                                                Eigen::Index block);
}  // namespace detail

/// The trajectory with ps and qs smoothed as above; the derivative members are dropped (they
/// would no longer match the poses). Name, query and ts are kept.
Trajectory smooth_poses(const Trajectory& traj, const SmoothingOptions& options);

}  // namespace cdmp
