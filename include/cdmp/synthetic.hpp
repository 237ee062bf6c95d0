// Synthetic demonstrations with known ground truth: the minimum-jerk SLERP family of the paper's
// simulation (Kramberger 2016, Sec. V-A), optionally with positions, 1-D or 2-D queries, and
// databases of such movements with seeded noise. The pieces a second family needs (demo names,
// query grids, the noise model and its generator) are separate so it can reuse them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "cdmp/min_jerk.hpp"
#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp::synthetic {

/// The minimum-jerk time scaling of every family (cdmp/min_jerk.hpp).
using cdmp::min_jerk;
using cdmp::min_jerk_d1;
using cdmp::min_jerk_d2;

/// A family of minimum-jerk SLERP movements, all from one start pose. A query s (1-D or 2-D,
/// in DEGREES, like the paper's valve angles) picks the goal: the goal orientation is the start
/// rotated in the world frame by s(0) degrees about `axis` and, for 2-D queries, then by s(1)
/// degrees about `axis2`: g = R(axis2, s(1)) * R(axis, s(0)) * q0. The goal position is
/// p_start + translation + position_per_query * s. Orientation moves along the shorter great arc
/// q(t) = exp(m(t/T) v) * q0 with the fixed half-angle log v = qlog_short(g * conj(q0)) (Eq. 8),
/// position along the straight line, both with the minimum-jerk profile m.
///
/// The defaults are a general-position start (not the identity, w > 0, so that every component
/// moves) and tilted axes (not coordinate axes), at the paper's database size: 2 s at 500 Hz.
struct SlerpFamily {
  Quat start = quat_wxyz(0.8, 0.2, -0.4, 0.4);  ///< common start orientation (normalized on use)
  Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 2);    ///< first rotation axis (normalized on use)
  Eigen::Vector3d axis2 = Eigen::Vector3d(2, -2, 1);  ///< second axis, 2-D queries only
  double duration = 2.0;                              ///< seconds
  double rate_hz = 500.0;  ///< samples per second; T = round(duration * rate) + 1 samples
  Eigen::Vector3d p_start = Eigen::Vector3d::Zero();      ///< m
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< m, goal - start at query 0
  Eigen::Matrix<double, 3, Eigen::Dynamic> position_per_query =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2);  ///< m per degree of each query dim
};

/// The goal orientation and position of `family` for `query` (see SlerpFamily). Throws
/// UsageError for a query of size other than 1 or 2, a non-finite query, or a zero axis.
Quat slerp_goal_orientation(const SlerpFamily& family, const Eigen::VectorXd& query);
Eigen::Vector3d slerp_goal_position(const SlerpFamily& family, const Eigen::VectorXd& query);

/// The exact trajectory for query s (size 1 or 2, degrees), with analytic velocities,
/// accelerations, angular velocities and angular accelerations (world frame):
/// omega_world = 2 m'(u)/T v, domega_world = 2 m''(u)/T^2 v (v the half-angle log above).
/// Time stamps t_j = duration * j / (T - 1), so the last one is exactly `duration`.
/// Name `name`, query s. Throws UsageError for a bad query, duration or rate.
Trajectory slerp_trajectory(const SlerpFamily& family, const Eigen::VectorXd& query,
                            const std::string& name = "truth");

/// Evenly spaced values: count values from lo to hi inclusive; count 1 gives {lo}.
/// Throws UsageError for count < 1 or non-finite bounds.
std::vector<double> linspace(double lo, double hi, int count);

/// Demo name "demo_07" for index 7 of `total` demos: zero-padded to at least two digits and to
/// as many as the largest index needs, so names sort in index order.
std::string demo_name(std::size_t index, std::size_t total);

/// A Gaussian random source that gives the same numbers for a seed on every platform
/// (std::normal_distribution is implementation-defined; mt19937_64 is not).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  /// A draw from N(0, 1).
  double operator()();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Measurement noise added to a clean trajectory.
struct NoiseSpec {
  /// Standard deviation of each component of a random rotation vector (full angle, world frame),
  /// left-multiplied onto every orientation sample, rad. 0 = none.
  double orientation_rad = 0.0;
  double position_m = 0.0;  ///< standard deviation of each position component, m. 0 = none.
  bool any() const { return orientation_rad > 0.0 || position_m > 0.0; }
};

/// Add `noise` to every sample of `traj` with draws from `gaussian`: p += N(0, sigma_m^2 I),
/// q <- normalized(from_rotation_vector(r) * q) with r ~ N(0, sigma_rad^2 I) (full angle). When
/// any noise is added, the derivative members are removed since they no longer match.
/// Throws UsageError for a negative or non-finite standard deviation.
void add_noise(Trajectory& traj, const NoiseSpec& noise, Gaussian& gaussian);

/// What a database holds: the grid of query angles (degrees) and the noise on its samples.
struct DatabaseSpec {
  int count = 11;  ///< demos along the first query dimension
  /// Demos along the second dimension; 0 makes queries 1-D. The database is then a grid of
  /// count x count2 demos, the second index running fastest.
  int count2 = 0;
  double angle_min = 0.0;  ///< degrees, first query dimension
  double angle_max = 90.0;
  double angle2_min = 0.0;  ///< degrees, second query dimension
  double angle2_max = 90.0;
  NoiseSpec noise;
  std::uint64_t seed = 20160101;  ///< seed of the noise; the same seed gives the same database
  bool derivatives = true;        ///< false drops the analytic derivatives from every demo
};

/// The queries of `spec`, in demo order: 1-D {a_i}, or 2-D {(a_i, b_j)} with j running fastest.
/// Throws UsageError for count < 1 or count2 < 0.
std::vector<Eigen::VectorXd> database_queries(const DatabaseSpec& spec);

/// The database of `spec`: one slerp_trajectory per query, named demo_00, demo_01, ... in the
/// order of database_queries, each holding its query; with noise added when spec.noise asks
/// (derivatives then omitted). The exact, noise-free trajectory for any query is
/// slerp_trajectory(family, query).
Database slerp_database(const SlerpFamily& family, const DatabaseSpec& spec);

/// A valve-turning family modelled on the paper's real-robot experiment (Sec. V-B): the hand
/// holds the handle of a valve at `radius` from its centre and turns it from the query angle
/// (degrees, in the valve's plane) to `end_angle`, so every movement ends in the same pose. The
/// valve frame is `plane` (its z axis is the valve's axis, tilted towards the robot); the hand's
/// orientation is q(theta) = plane * Rz(theta) * grasp and its position
/// p(theta) = center + plane * (r cos theta, r sin theta, 0), with theta following the
/// minimum-jerk profile from the query angle to end_angle in `duration` seconds.
struct ValveFamily {
  Eigen::Vector3d center = Eigen::Vector3d(0.55, 0.1, 0.35);  ///< valve centre, m
  Quat plane = quat_wxyz(0.9, 0.3, -0.3, 0.1);  ///< valve frame in the world (normalized on use)
  Quat grasp = quat_wxyz(0.5, -0.5, 0.5, 0.5);  ///< hand in the handle frame (normalized on use)
  double radius = 0.12;                         ///< m
  double end_angle = 90.0;                      ///< degrees, common to every movement
  double duration = 3.0;                        ///< nominal seconds
  double rate_hz = 500.0;                       ///< samples per second
};

/// The variation of human demonstrations added to each valve demo (0 switches a part off).
struct HumanVariation {
  double duration_rel = 0.1;  ///< standard deviation of the relative change of the duration
  /// Standard deviation of the amplitude a of the time warp w(u) = u + a sin(2 pi u)/(2 pi)
  /// (uneven speed); |a| is clipped to 0.5 so that time keeps running forward.
  double speed_warp = 0.2;
  double tremor_rad = 0.003;  ///< amplitude of the orientation tremor, rad (full angle)
  double tremor_m = 0.0005;   ///< amplitude of the position tremor, m
  double tremor_hz = 9.0;     ///< tremor frequency, Hz (physiological tremor is 8-12 Hz)
};

/// A valve database: the query angles, the human variation and the sensor noise.
struct ValveSpec {
  std::vector<double> angles = {-45.0, -22.5, 0.0, 22.5, 45.0};  ///< degrees, one demo each
  HumanVariation variation;
  NoiseSpec noise = {0.002, 0.0003};  ///< sensor noise on every sample
  std::uint64_t seed = 20160101;
};

/// The exact, noise-free valve movement for query s (size 1, the start angle in degrees), with
/// analytic derivatives: omega_world = theta' (plane * z), positions on the handle's circle.
/// Throws UsageError for a bad query, duration, rate or radius.
Trajectory valve_trajectory(const ValveFamily& family, const Eigen::VectorXd& query,
                            const std::string& name = "truth");

/// The valve database: one demo per angle of `spec`, named demo_00, ..., each with its query,
/// varied as `spec.variation` says (its own duration, uneven speed, tremor) and with sensor
/// noise; derivatives are omitted whenever anything was varied or noised (a human recording
/// has none). The noise-free truth of a query is valve_trajectory(family, query).
Database valve_database(const ValveFamily& family, const ValveSpec& spec);

}  // namespace cdmp::synthetic
