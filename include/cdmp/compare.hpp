// Comparing trajectories sample by sample: the orientation distance of Eq. 9 (Kramberger 2016)
// and the position distance, with summary statistics. The second trajectory is evaluated on the
// first one's time stamps (SLERP for orientation, linear for position) when they differ.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cdmp/alignment.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// How two trajectories are lined up in time.
struct CompareOptions {
  /// Seconds by which the second trajectory may fall short of the first one's time span at
  /// either end and still count as covering it (the end samples are then held).
  double time_tolerance = 1e-6;
  /// Compare only at the first one's time stamps that the second covers, instead of refusing a
  /// second trajectory that does not cover the whole span.
  bool overlap_only = false;
  /// Ends the message of a refused comparison, telling how to ask for overlap_only (a tool
  /// names its option here).
  std::string overlap_hint = "compare over the overlap only to accept this";
  /// Shape only: b is aligned to a by dynamic time warping (dtw_align, cdmp/alignment.hpp) and
  /// each sample of a is compared with b at the time of b it matches (Alignment::time_map), so
  /// that a difference in timing alone costs nothing. b then needs to cover nothing (both are
  /// matched end to end; time_tolerance and overlap_only do not apply). The two are matched on
  /// about as many samples each, at most 1000 (matched_times), and b is evaluated between all
  /// of its samples.
  std::optional<DtwOptions> align;
};

/// Summary of a series of non-negative distances d_j.
struct DistanceStats {
  double max = 0.0;       ///< max_j d_j
  double t_at_max = 0.0;  ///< time stamp of the (first) maximum, s
  double rms = 0.0;       ///< sqrt(mean_j d_j^2)
  double mean = 0.0;      ///< mean_j d_j
  double final = 0.0;     ///< d at the last compared time stamp
};

/// The comparison of one pair of trajectories, at K time stamps of the first one.
struct Comparison {
  std::string name;           ///< the first trajectory's demo name
  Eigen::VectorXd ts;         ///< (K) compared time stamps, s (the first one's)
  Eigen::VectorXd d_rads;     ///< (K) orientation distance of Eq. 9, rad, sign-invariant
  Eigen::VectorXd d_ms;       ///< (K) Euclidean position distance, m
  bool interpolated = false;  ///< the second was evaluated between its own samples
  DistanceStats orientation;  ///< of d_rads, rad
  DistanceStats position;     ///< of d_ms, m
};

/// The statistics of distances `ds` at time stamps `ts` (same size >= 1).
DistanceStats distance_stats(const Eigen::VectorXd& ts, const Eigen::VectorXd& ds);

/// Compare `b` with `a` at a's time stamps (or, with options.align, at the times of b that a's
/// samples match). When the stamps are not identical, b is evaluated
/// at them by SLERP between its neighbouring orientations and linear interpolation of its
/// positions. Throws DataError, placed at `where_b`, when b does not cover a's time span
/// (beyond options.time_tolerance) unless options.overlap_only, and when the two do not overlap
/// at any of a's time stamps.
Comparison compare_trajectories(const Trajectory& a, const Trajectory& b,
                                const CompareOptions& options = {},
                                const std::string& where_b = "");

/// Compare two databases: when each holds one demo, those two (whatever their names); else
/// both must hold the same demo names, and each of a's demos is compared with b's demo of that
/// name (results in a's order). Throws DataError naming what is missing where.
std::vector<Comparison> compare_databases(const Database& a, const Database& b,
                                          const CompareOptions& options = {},
                                          const std::string& where_a = "",
                                          const std::string& where_b = "");

/// Statistics over all compared samples of several comparisons.
struct PooledStats {
  Eigen::Index samples = 0;     ///< compared samples in all
  std::string name_at_max_rad;  ///< the demo holding the largest orientation distance
  std::string name_at_max_m;    ///< the demo holding the largest position distance
  DistanceStats orientation;    ///< rad; t_at_max is within demo name_at_max_rad
  DistanceStats position;       ///< m; t_at_max is within demo name_at_max_m
};

/// Pool several comparisons: max, RMS and mean over every sample; `final` is the largest final
/// value. Throws DataError when there is nothing to pool.
PooledStats pool(const std::vector<Comparison>& comparisons);

}  // namespace cdmp
