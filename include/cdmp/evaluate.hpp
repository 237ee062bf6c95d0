// Evaluation of the generalization (cdmp/generalize.hpp) on its own database: each demo
// generalized from the others (leave-one-out) against its recording and against the nearest other
// demo, and the bandwidth of Eq. 17 chosen by it.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cdmp/alignment.hpp"
#include "cdmp/generalize.hpp"
#include "cdmp/prepared_database.hpp"
#include "cdmp/rollout.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// Which start a demo left out is generalized for.
enum class LooStart {
  generalized,  ///< the generalized start (Eqs. 28-31), the paper's
  recorded,     ///< the demo's own recorded start pose (GeneralizeOptions::start_position)
};

/// A prediction of a demo compared on the demo's own time stamps (from its start), the
/// prediction held at its end pose when it is shorter: timing and shape together. NaN when there
/// is no prediction.
struct TimedError {
  double rms_orientation_rad = std::numeric_limits<double>::quiet_NaN();  ///< Eq. 9, RMS
  double rms_position_m = std::numeric_limits<double>::quiet_NaN();
  double max_orientation_rad = std::numeric_limits<double>::quiet_NaN();
  double max_position_m = std::numeric_limits<double>::quiet_NaN();
};

/// The error of generalizing one demo from all the others.
struct LeaveOneOutResult {
  std::string name;
  Eigen::VectorXd query;
  bool ok = false;                   ///< false: the demo could not be generalized from the others
  std::string error;                 ///< why not, when !ok
  double max_orientation_rad = 0.0;  ///< max Eq. 9 distance, rollout vs recording
  double max_position_m = 0.0;       ///< max position distance
  /// The baseline: simply taking the nearest other demo's recording (at equal phase).
  std::string nearest;
  double nearest_max_orientation_rad = 0.0;
  double nearest_max_position_m = 0.0;
  /// Timed errors (TimedError) of the generalization and of three baselines: the nearest other
  /// demo's recording; the kernel-weighted mean of the other demos' recordings (Eq. 17's weights
  /// at the bandwidth used; positions and durations averaged, orientations by the Karcher mean,
  /// at equal phase); and the plain mean of all the other demos likewise.
  TimedError timed, nearest_timed, kernel_mean_timed, mean_timed;
  /// The same four shape only, when leave_one_out is given DTW options: the left-out demo
  /// aligned to each prediction by dynamic time warping (CompareOptions::align), each of its
  /// samples compared with the prediction at the time it matches.
  TimedError shape, nearest_shape, kernel_mean_shape, mean_shape;
  /// A reference of timing alone, timed and shape only: the left-out demo's own recording (its
  /// path and speed profile) re-timed uniformly to the duration the other demos predict, the
  /// kernel-weighted mean of their durations (kernel_mean's). A prediction of perfect shape whose
  /// one error is that duration: zero when it equals the demo's own. NaN with no demo in the
  /// kernel.
  TimedError own_path_timed, own_path_shape;
};

/// For every demo of `db` (the same database `prepared` was built from): generalize its query
/// from the others, integrate the result at options.servo_dt with `integrator` and compare with
/// the recording at equal phase (the recording's time stamps scaled by tau / tau_i); and, as the
/// baseline, compare it with the recording of the nearest other demo (Eq. 15) at equal phase.
/// With start = recorded, each demo is generalized for its own recorded start pose. With
/// `shape`, the shape-only errors are computed too, by DTW with these options.
std::vector<LeaveOneOutResult> leave_one_out(const PreparedDatabase& prepared, const Database& db,
                                             const GeneralizeOptions& options,
                                             LooStart start = LooStart::generalized,
                                             Integrator integrator = Integrator::euler,
                                             const std::optional<DtwOptions>& shape = {});

/// The candidate multiples of the median query spacing that choose_bandwidth tries by default.
inline const std::vector<double> kBandwidthFactors = {1.25, 1.5, 2.0, 2.5, 3.0, 4.0};

/// The bandwidth chosen by leave-one-out: among candidate multiples of the median spacing, the
/// one with the smallest RMS over demos of the max orientation error, considering only
/// bandwidths at which every demo can be generalized from the others. Throws DataError when none
/// qualifies.
double choose_bandwidth(const PreparedDatabase& prepared, const Database& db,
                        const GeneralizeOptions& options,
                        const std::vector<double>& factors = kBandwidthFactors,
                        LooStart start = LooStart::generalized);

}  // namespace cdmp
