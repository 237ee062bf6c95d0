// Generalization of Cartesian DMPs to an unseen query (Kramberger 2016, Sec. IV, Eqs. 14-31;
// position shape after Ude et al. 2010). A database is prepared once (cdmp/prepared_database.hpp);
// then any number of queries are answered, each producing a plain CartesianDmp that cdmp-run runs.
// A query passes through stages, each in one place: the neighbours and their kernel weights
// (Eq. 17) and the coefficient model's coefficients (cdmp/coefficient_model.hpp); tau, start and
// goal (Eqs. 28-31); the pooled fit of Eq. 22 of the position forcing targets and the orientation
// method's targets; the orientation method's sampling (cdmp/orientation_method.hpp); the blend
// into the generalized start and to rest at the goal; the re-fit of the orientation DMP.
// Leave-one-out and the choice of bandwidth are in cdmp/evaluate.hpp.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cdmp/coefficient_model.hpp"
#include "cdmp/dmp.hpp"
#include "cdmp/lwr.hpp"
#include "cdmp/orientation_method.hpp"
#include "cdmp/prepared_database.hpp"

namespace cdmp {

/// Per-query choices.
struct GeneralizeOptions {
  GeneralizeMethod method = GeneralizeMethod::paper;  ///< the orientation method
  /// The coefficient model of every regressed quantity (cdmp/coefficient_model.hpp).
  lwr::LocalModel local_model = lwr::LocalModel::constant;
  lwr::MeanOptions mean;  ///< the mean on S^3 for start and goal orientation (Eqs. 30, 31)
  /// Kernel bandwidth h of Eq. 17 in scaled query units; <= 0 means the database's default.
  double bandwidth = 0.0;
  /// Step (s) at which Eq. 26 is sampled for the re-fit of the orientation DMP (servo rate).
  double servo_dt = 0.001;
  /// Fraction of the generalized tau over which the sampled orientation is blended into the
  /// generalized start (first part) and goal (last part) before the re-fit; in (0, 0.5].
  /// Within the end's window the blend replaces r(x) by its end value r_end, which a movement
  /// still approaching its goal has not reached: on the simulation experiment 0.05 has the worst
  /// interior error 2.0e-5 rad, 0.1 has 7.4e-5, 0.2 3.9e-4 (README, "The paper's simulation
  /// experiment"); below 0.05 the Eq. 21 fit error near the end grows back (0.03: 2.1e-5).
  double blend_fraction = 0.05;

  /// Start adaptation (issue 15): the actual start pose, when known. The offset from the
  /// generalized start (Eqs. 28-31's weighted mean of the starts) fades out over the movement in
  /// the generalized trajectory itself, which is then re-fitted: the orientation offset
  /// e = qlog_short(q_start * conj(q0)) (half angle, world frame) as qexp(w(t) e) * q(t), the
  /// position one additively, p(t) + w(t) (p_start - p0), with w(t) = 1 - s(t / (f tau)), s the
  /// minimum-jerk scaling (cdmp/min_jerk.hpp, Flash and Hogan 1985) and f = start_fade. w falls
  /// from 1 to 0 with zero first and second derivatives at both ends, so the start velocity and
  /// acceleration, the goal and the rest at the goal are kept. Empty: the generalized start.
  std::optional<Eigen::Vector3d> start_position;  ///< m
  std::optional<Quat> start_orientation;
  /// f above: the share of tau over which the start offset fades out, in (0, 1].
  double start_fade = 1.0;
};

/// What one generalization used, for reports and tests.
struct GeneralizeDiagnostics {
  double bandwidth = 0.0;                  ///< h actually used
  std::vector<lwr::Neighbour> neighbours;  ///< demos with K > 0
  Eigen::VectorXd coefficients;            ///< the coefficient model's, one per neighbour
  Eigen::Index nearest = -1;               ///< k of Eq. 15
  /// The largest rotation angle (Eq. 9, rad) of a neighbour's start or goal orientation from the
  /// reference of its mean on S^3 (lwr::sphere_mean): a tool notes a large one.
  double orientation_spread = 0.0;
  /// The predictive standard deviation of the goal, from a coefficient model that has one (gpr):
  /// position (m, the norm over x, y, z) and orientation (rad of rotation, likewise).
  std::optional<double> goal_std_position_m;
  std::optional<double> goal_std_orientation_rad;
  /// The generalized orientation sampled at servo rate before blending and re-fit: Eq. 26 for
  /// the paper's method, the normalized component mean for the naive one. ts (T), qs (T).
  Eigen::VectorXd ts;
  std::vector<Quat> qs;
  /// The same after blending into the generalized start and goal: the re-fit's data. (T)
  std::vector<Quat> qs_blended;

  /// The difference vectors of one neighbour (the paper's method).
  struct DemoDifferences {
    Eigen::VectorXd ts;  ///< (T_i) the demo's time stamps from its start, s
    Eigen::VectorXd xs;  ///< (T_i) its phases (Eq. 20)
    /// (T_i x 3) r_ij = qlog_short(q_ij * conj(q_k(x_ij))) (Eq. 19; half-angle log, Eq. 8)
    MatrixX3 rs;
  };
  /// The paper's method: the difference vectors of every neighbour, in the order of
  /// `neighbours` (the data of Eq. 22), and the fitted r(x) of Eq. 21 at `ts` (T x 3, half-angle,
  /// before blending), so that qs[j] = +-qexp(rs.row(j)) * q_k (Eq. 26; qs is made
  /// sign-continuous after). Empty for the naive method.
  std::vector<DemoDifferences> differences;
  MatrixX3 rs;
};

/// The generalized DMP for `query` (Eq. 14) from the prepared database `db`. `name` is stored in
/// it. `exclude` (or -1) leaves one demo out (leave-one-out). Throws DataError when no demo lies
/// inside the kernel, when the coefficient model lacks demos, when the orientations to average
/// are further apart than options.mean.max_spread.
CartesianDmp generalize(const PreparedDatabase& db, const Eigen::VectorXd& query,
                        const GeneralizeOptions& options, const std::string& name = "",
                        Eigen::Index exclude = -1, GeneralizeDiagnostics* diagnostics = nullptr);

/// A start orientation as a caller gives it (w, x, y, z; GeneralizeOptions::start_orientation):
/// unit to the tolerance of trajectories read (ValidationOptions::norm_tolerance, 1e-2), returned
/// normalized. Throws DataError at `place` (a file:line, an option's name) otherwise or when a
/// component is not finite. lwr-generalize and the Python module both read starts through it.
Quat start_orientation_of(const Eigen::Vector4d& wxyz, const std::string& place);

}  // namespace cdmp
