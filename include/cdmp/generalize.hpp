// Generalization of Cartesian DMPs to an unseen query (Kramberger 2016, Sec. IV, Eqs. 14-31;
// position shape after Ude et al. 2010). A database is prepared once (each demo fitted, its DMP
// integrated densely unless the database is large, its phases, sample weights and the position
// right-hand side of Eq. 22 stored); then any number of queries are answered, each producing a
// plain CartesianDmp that cdmp-run runs. The prepared database does not refer to the raw one.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "cdmp/dmp.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/lwr.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// How the orientation shape is generalized.
enum class GeneralizeMethod {
  /// The paper: difference vectors to the nearest demo's DMP (Eqs. 15, 18-20), their RBF weights
  /// by the kernel-weighted least squares of Eq. 22, q(x) = qexp(r(x)) * q_k(x) (Eq. 26).
  paper,
  /// The comparison the paper argues against (Sec. IV-B): kernel-weighted regression of the
  /// quaternion components of the demos' DMP trajectories at equal phase, then normalization.
  naive,
};

/// How the samples of one demo are weighted in the pooled fits of Eq. 22.
enum class SampleWeighting {
  /// Each sample by its share of the demo's duration (trapezoid rule), so a demo's total weight
  /// is its kernel weight whatever its sample rate (the project's answer to Eq. 22).
  duration,
  /// Every sample 1, Eq. 22 literally: a demo recorded at a higher rate weighs more.
  per_sample,
};

/// Query-independent choices, fixed when the database is prepared.
struct PrepareOptions {
  FitOptions fit;  ///< N, constants, ridge, smoothing: used for every demo and for the re-fit
  SampleWeighting weighting = SampleWeighting::duration;
  /// Per-dimension query scale (D): distances are |(s - s_i) ./ scale|. Empty = all ones.
  Eigen::VectorXd query_scale;
  /// Time step (s) at which each demo's fitted DMP is integrated, to read q_k(x) between
  /// samples by SLERP (Eqs. 16, 19).
  double dense_dt = 0.001;
  /// The demos' DMPs are integrated once, when preparing, while these rollouts (orientations and
  /// times at dense_dt) take at most this many bytes in all; beyond it a query integrates the
  /// DMPs it reads (the nearest demo's; every neighbour's for the naive method), so that a large
  /// database is held in memory of the order of its samples. The results are the same.
  std::size_t max_dense_bytes = std::size_t{64} << 20;
};

/// Per-query choices.
struct GeneralizeOptions {
  GeneralizeMethod method = GeneralizeMethod::paper;
  lwr::LocalModel local_model = lwr::LocalModel::constant;
  lwr::MeanOptions mean;  ///< the mean on S^3 for start and goal orientation (Eqs. 30, 31)
  /// Kernel bandwidth h of Eq. 17 in scaled query units; <= 0 means the database's default.
  double bandwidth = 0.0;
  /// Step (s) at which Eq. 26 is sampled for the re-fit of the orientation DMP (servo rate).
  double servo_dt = 0.001;
  /// Fraction of the generalized tau over which the sampled orientation is blended into the
  /// generalized start (first part) and goal (last part) before the re-fit; in (0, 0.5].
  double blend_fraction = 0.1;
};

/// What one generalization used, for reports and tests.
struct GeneralizeDiagnostics {
  double bandwidth = 0.0;                  ///< h actually used
  std::vector<lwr::Neighbour> neighbours;  ///< demos with K > 0
  Eigen::VectorXd coefficients;            ///< local-model coefficients, one per neighbour
  Eigen::Index nearest = -1;               ///< k of Eq. 15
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

/// A database prepared for generalization. Every demo needs a query of the same dimension.
class PreparedDatabase {
 public:
  /// The default bandwidth is this multiple of the median nearest-neighbour spacing of the
  /// (scaled) queries: a query midway between two demos then sees them and their next
  /// neighbours on a regular grid.
  static constexpr double kDefaultBandwidthFactor = 2.0;

  /// Prepare `db` (fits every demo, integrates its DMP, phases, sample weights, position
  /// right-hand side); `db` may be released afterwards. `where` names the database in messages.
  /// Throws DataError for demos without a query, queries of different dimensions, fewer than 1
  /// demo, or a demo that cannot be fitted.
  PreparedDatabase(const Database& db, const PrepareOptions& options, const std::string& where);

  Eigen::Index size() const { return static_cast<Eigen::Index>(demos_.size()); }
  Eigen::Index dim() const { return queries_.rows(); }
  const PrepareOptions& options() const { return options_; }
  const lwr::QueryIndex& index() const { return index_; }
  /// (D x M) the demos' queries, unscaled.
  const Eigen::MatrixXd& queries() const { return queries_; }
  /// The DMP fitted to demo i.
  const CartesianDmp& demo_dmp(Eigen::Index i) const { return at(i).dmp; }
  const std::string& demo_name(Eigen::Index i) const { return at(i).dmp.name; }
  /// index().median_spacing(), computed once when preparing.
  double median_spacing() const { return median_spacing_; }
  /// kDefaultBandwidthFactor times the median query spacing (scaled units). Throws DataError
  /// for a database with fewer than two distinct queries.
  double default_bandwidth() const;
  /// True when the demos' DMP rollouts were kept when preparing (see max_dense_bytes).
  bool keeps_rollouts() const { return keeps_rollouts_; }

  /// The generalized DMP for `query` (Eq. 14). `name` is stored in it. `exclude` (or -1) leaves
  /// one demo out (leave-one-out). Throws DataError when no demo lies inside the kernel, when
  /// the local model lacks demos, when the orientations to average do not belong together.
  CartesianDmp generalize(const Eigen::VectorXd& query, const GeneralizeOptions& options,
                          const std::string& name = "", Eigen::Index exclude = -1,
                          GeneralizeDiagnostics* diagnostics = nullptr) const;

 private:
  /// A demo's DMP integrated at dense_dt: its orientations, read between samples by SLERP.
  struct Rollout {
    Eigen::VectorXd ts;    ///< (T') s, from 0 in steps of dt (the last one may be shorter)
    std::vector<Quat> qs;  ///< (T')
    /// (T' - 1) qlog_short(qs[j + 1] * conj(qs[j])): the half-angle logs of SLERP's steps
    std::vector<Eigen::Vector3d> steps;
    double dt = 0.0;
    /// The orientation at time t (s, clamped to [0, ts(T'-1)]).
    Quat at(double t) const;
  };
  struct Demo {
    CartesianDmp dmp;          ///< fitted to the demo (tau_i, starts, goals of Eq. 27)
    Eigen::VectorXd ts;        ///< (T_i) time stamps from 0
    std::vector<Quat> qs;      ///< (T_i) orientations as fitted (prepared), sign-continuous
    Eigen::VectorXd xs;        ///< (T_i) phases of Eq. 20
    Eigen::VectorXd sample_w;  ///< (T_i) weights of the samples in Eq. 22
    /// X^T W F_p (N x 3) of the position forcing targets; X^T W X is formed per query, from the
    /// same regressors as the orientation's right-hand side.
    Eigen::MatrixXd rhs_p;
    Rollout rollout;  ///< empty unless keeps_rollouts()
  };
  const Demo& at(Eigen::Index i) const { return demos_[static_cast<std::size_t>(i)]; }
  /// Integrate `dmp` from 0 to tau at dt as rollout() does, into `out`.
  static void integrate(const CartesianDmp& dmp, double dt, Rollout& out);
  /// The demo's DMP rollout: the kept one, or integrated into `scratch`.
  const Rollout& rollout_of(const Demo& demo, Rollout& scratch) const;

  PrepareOptions options_;
  std::string where_;
  std::vector<Demo> demos_;
  Eigen::MatrixXd queries_;  ///< (D x M)
  lwr::QueryIndex index_;
  double median_spacing_ = 0.0;
  bool keeps_rollouts_ = false;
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
};

/// For every demo of `db` (the same database `prepared` was built from): generalize its query
/// from the others, integrate the result at options.servo_dt and compare with the recording at
/// equal phase (the recording's time stamps scaled by tau / tau_i); and, as the baseline, compare
/// it with the recording of the nearest other demo (Eq. 15) at equal phase.
std::vector<LeaveOneOutResult> leave_one_out(const PreparedDatabase& prepared, const Database& db,
                                             const GeneralizeOptions& options);

/// The bandwidth chosen by leave-one-out: among candidate multiples of the median spacing, the
/// one with the smallest RMS over demos of the max orientation error, considering only
/// bandwidths at which every demo can be generalized from the others. Throws DataError when none
/// qualifies.
double choose_bandwidth(const PreparedDatabase& prepared, const Database& db,
                        const GeneralizeOptions& options,
                        const std::vector<double>& factors = {1.25, 1.5, 2.0, 2.5, 3.0, 4.0});

}  // namespace cdmp
