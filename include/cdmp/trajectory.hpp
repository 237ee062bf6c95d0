// The trajectory model: one recorded or generated Cartesian movement, and a database of them.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cdmp/quaternion.hpp"

namespace cdmp {

using MatrixX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

/// One Cartesian movement sampled at T time stamps. Shapes are written beside each member.
/// Angular velocity and acceleration are in the world (base) frame: the orientation DMP
/// multiplies on the left (Eq. 11), so d/dt q = 1/2 (0, omega_world) * q (Eq. 6).
struct Trajectory {
  std::string name;                      ///< demo name; unique within a database
  Eigen::VectorXd query;                 ///< task parameters s_i (Eq. 13); empty when none is known
  Eigen::VectorXd ts;                    ///< (T) time stamps in seconds, strictly increasing
  MatrixX3 ps;                           ///< (T x 3) positions in metres
  std::vector<Quat> qs;                  ///< (T) unit orientations, (w, x, y, z) in files
  std::optional<MatrixX3> vs;            ///< (T x 3) linear velocities, m/s
  std::optional<MatrixX3> as;            ///< (T x 3) linear accelerations, m/s^2
  std::optional<MatrixX3> omegas_world;  ///< (T x 3) angular velocities, rad/s, world frame
  std::optional<MatrixX3> domegas_world;  ///< (T x 3) angular accelerations, rad/s^2, world frame

  Eigen::Index size() const { return ts.size(); }
  double duration() const { return ts.size() ? ts(ts.size() - 1) - ts(0) : 0.0; }
};

/// A database of demonstrations (Eqs. 12, 13): each with a name and a query vector.
using Database = std::vector<Trajectory>;

/// What validate() did to the quaternions it accepted, for a caller that wants to say so (the
/// tools print a note; the library never prints).
struct NormalizationReport {
  std::size_t count = 0;  ///< quaternions normalized: off unit norm by more than rounding
  double largest = 0.0;   ///< the largest | |q| - 1 | among them
};

/// What validate() accepts.
struct ValidationOptions {
  /// Quaternions with | |q| - 1 | <= this are normalized; beyond it they are an error. 1e-2
  /// takes recordings as they come (float32 sensors round to 1e-7, a downsampled recording is
  /// off by 1e-6; man/cdmp-formats.5) and still refuses what is not an orientation.
  double norm_tolerance = 1e-2;
  /// A trajectory needs at least this many samples.
  Eigen::Index min_samples = 2;
  /// When set, validate() adds every quaternion it normalizes to it.
  NormalizationReport* normalized = nullptr;
  /// Time stamps that do not look like seconds are an error that suggests their unit: a
  /// movement longer than an hour, or a median step under 10 us or over 10 s (nanoseconds read
  /// as seconds make a 2e9 s movement; man/cdmp-formats.5). Off when the caller knows the unit.
  bool check_time_unit = true;
  /// The unit ("ms", "us", "ns") the caller divided the time stamps by, or empty: with one, a
  /// median step still under 10 us is an error (stamps in seconds read as ns step by 1e-12 s;
  /// a recording that fast is not one of a robot arm).
  std::string time_unit_given;
};

/// Check one trajectory and normalize its quaternions: equal lengths of all members, at least
/// min_samples, finite numbers, strictly increasing time (in seconds, see check_time_unit), unit
/// quaternions within the tolerance.
/// Throws DataError whose place is `where` (a file name, optionally with the demo).
void validate(Trajectory& traj, const ValidationOptions& options, const std::string& where);

/// validate() every demo, and check that names are unique and that all non-empty queries have
/// the same dimension.
void validate(Database& db, const ValidationOptions& options, const std::string& where);

}  // namespace cdmp
