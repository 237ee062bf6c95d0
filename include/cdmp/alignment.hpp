// Time alignment of two demonstrations by dynamic time warping (DTW): the monotone matching of
// their samples that minimizes the summed pose distance, for aligning the phases of demos before
// they are averaged (issue 15, item 2). The recursion is Sakoe and Chiba's symmetric form with a
// slope constraint and an adjustment window: H. Sakoe, S. Chiba, "Dynamic programming algorithm
// optimization for spoken word recognition", IEEE Trans. ASSP 26(1), 1978, pp. 43-49 (Table I,
// symmetric forms for P = 0, 1, 2; Sec. III-B, the adjustment window |i - j| <= r).
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// Whether the demos' (or two trajectories') time axes are aligned before they are compared or
/// averaged: not at all (equal time, or equal phase), or by dtw_align.
enum class TimeAlignment { none, dtw };

/// How dtw_align matches two trajectories.
struct DtwOptions {
  /// Length (m) that counts as much as 1 rad of rotation in the local distance
  /// (pose_distance), > 0.
  double length_scale = 0.1;
  /// Sakoe and Chiba's slope constraint P: 0 (the symmetric form without constraint), 1 (a step
  /// along one time axis only is followed by a diagonal one: local slopes in [1/2, 2]) or 2 (by
  /// two: slopes in [2/3, 3/2]).
  int slope = 1;
  /// The adjustment window r as a share of the longer trajectory's samples: a matched pair (i, j)
  /// lies within r of the diagonal from (0, 0) to (n - 1, m - 1), |j - i (m - 1) / (n - 1)| <= r.
  /// In (0, 1]; 1 is no window.
  double window = 1.0;
};

/// The matching dtw_align finds between a (n samples) and b (m samples).
struct Alignment {
  /// The warping path: pairs (i, j) of matched sample indices, from (0, 0) to (n - 1, m - 1),
  /// neither index decreasing, each step advancing i, j or both by 1.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> path;
  /// Sakoe and Chiba's normalized distance: the weighted sum of local distances along the path
  /// divided by n + m (rad; 0 for identical trajectories).
  double distance = 0.0;
  /// (n) For each sample i of a, the time of b it matches: the mean of b's time stamps over the
  /// path's pairs (i, j), with time_map(0) = b.ts(0) and time_map(n - 1) = b.ts(m - 1).
  /// Non-decreasing.
  Eigen::VectorXd time_map;
};

/// Throws UsageError unless `options` are valid: length_scale finite and > 0, window in (0, 1],
/// slope 0, 1 or 2 (dtw_align checks them too; a caller can check them before any work).
void check_dtw_options(const DtwOptions& options);

/// The local distance of DTW between two poses: the rotation angle between the orientations
/// (Kramberger et al. 2016, Eq. 9, rad) plus the distance between the positions divided by
/// length_scale.
double pose_distance(const Quat& qa, const Eigen::Vector3d& pa, const Quat& qb,
                     const Eigen::Vector3d& pb, double length_scale);

/// The pose of `t` at `time` (s, clamped to its span): SLERP between the neighbouring
/// orientations, linear between the positions.
void pose_at(const Trajectory& t, double time, Quat& q, Eigen::Vector3d& p);

/// Every k-th sample of `t` (time stamps, positions, orientations; k >= 1), its last sample
/// kept: a trajectory short enough for dtw_align's n m table.
Trajectory every_kth_sample(const Trajectory& t, Eigen::Index k);

/// For each sample of a, the time of b it matches (Alignment::time_map) when both are first
/// reduced to about the same number of samples, at most max_samples (every k-th sample, see
/// every_kth_sample) and aligned by dtw_align: the time map of the reduced a, interpolated
/// linearly over a's time stamps. Keeps the n m table of dtw_align small whatever the sample
/// rates of the two. Throws like dtw_align.
Eigen::VectorXd matched_times(const Trajectory& a, const Trajectory& b, const DtwOptions& options,
                              Eigen::Index max_samples = 1000);

/// The dynamic time warping of b onto a on pose_distance, under the slope constraint and window
/// of `options`. Cost O(n m) time and 9 n m bytes of memory. Throws
/// UsageError for bad options or a trajectory without samples, DataError (place: b's name) when
/// the slope constraint and window admit no path between the two lengths.
Alignment dtw_align(const Trajectory& a, const Trajectory& b, const DtwOptions& options = {});

}  // namespace cdmp
