// A database of demonstrations prepared for generalization (Kramberger 2016, Sec. IV): each demo
// fitted once, its DMP integrated densely unless the database is large, its phases, sample
// weights and the position right-hand side of Eq. 22 stored, its query in a k-d tree. Answering a
// query (cdmp/generalize.hpp) only reads it; the prepared database does not refer to the raw one.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "cdmp/alignment.hpp"
#include "cdmp/dmp.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/lwr.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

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
  /// Time alignment of the demos before the regression (issue 15). none: the paper's equal
  /// phase. dtw: each demo is matched to the reference demo (reference()) by dynamic time warping
  /// (dtw_align, Sakoe and Chiba 1978) with the options `dtw`, and replaced by its poses at the
  /// reference's aligned samples (re-stamped to its own duration), so that equal phase is
  /// aligned phase; its time warp is kept (Demo::warp), and generalize() regresses the warps
  /// over the query like the shapes and re-times the generalized shape by the result.
  TimeAlignment align = TimeAlignment::none;
  DtwOptions dtw;  ///< of align = dtw; length_scale is --align-scale
};

/// A database prepared for generalization. Every demo needs a query of the same dimension.
class PreparedDatabase {
 public:
  /// The default bandwidth is this multiple of the median nearest-neighbour spacing of the
  /// (scaled) queries: a query midway between two demos then sees them and their next
  /// neighbours on a regular grid.
  static constexpr double kDefaultBandwidthFactor = 2.0;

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
  /// One demo as prepared.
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
    /// With align = dtw: (kWarpSamples) the demo's time warp, u_k = k / (kWarpSamples - 1) of
    /// the reference's duration -> the share of the demo's own duration at which the pose it
    /// matches there was recorded; from 0 to 1, non-decreasing. Empty without alignment.
    Eigen::VectorXd warp;
  };

  /// Samples of Demo::warp.
  static constexpr Eigen::Index kWarpSamples = 101;

  /// Prepare `db` (fits every demo, integrates its DMP, phases, sample weights, position
  /// right-hand side); `db` may be released afterwards. `where` names the database in messages.
  /// Throws DataError for demos without a query, queries of different dimensions, fewer than 1
  /// demo, or a demo that cannot be fitted.
  PreparedDatabase(const Database& db, const PrepareOptions& options, const std::string& where);

  /// Called with each demo of a database in turn; the demo is not kept.
  using DemoVisitor = std::function<void(const Trajectory& demo)>;
  /// Hands every demo of a database to its visitor, in order, the same ones each time it is
  /// called (a reader of a file, read again on each call).
  using DemoSource = std::function<void(const DemoVisitor& visit)>;
  /// The same preparation from demos read as they come, so that the raw database is never held:
  /// each demo is prepared and dropped before the next is read, and the memory is the prepared
  /// database's and one demo's. With options.fit.basis_search the source is read twice (each
  /// demo's N first, then the fits with the largest of them, as Eq. 22 needs one N); a demo
  /// that differs in the second read from the first (another count or name) is a DataError.
  /// With alignment (options.align = dtw) the source is read three times, four with a basis
  /// search: the queries (which give the reference), the reference, each demo's N on its aligned
  /// copy (keeping its DTW match, one time per reference sample), the fits; the memory is the
  /// prepared database's, the reference's, one demo's and those matches. The same errors as that
  /// constructor's;
  /// a demo's query is checked when it comes, so with several faults the first demo's is
  /// reported.
  PreparedDatabase(const DemoSource& source, const PrepareOptions& options,
                   const std::string& where);

  Eigen::Index size() const { return static_cast<Eigen::Index>(demos_.size()); }
  Eigen::Index dim() const { return queries_.rows(); }
  const PrepareOptions& options() const { return options_; }
  /// The name of the database in messages, as given when preparing.
  const std::string& where() const { return where_; }
  const lwr::QueryIndex& index() const { return index_; }
  /// (D x M) the demos' queries, unscaled.
  const Eigen::MatrixXd& queries() const { return queries_; }
  /// Demo i as prepared.
  const Demo& demo(Eigen::Index i) const { return demos_[static_cast<std::size_t>(i)]; }
  /// The DMP fitted to demo i.
  const CartesianDmp& demo_dmp(Eigen::Index i) const { return demo(i).dmp; }
  const std::string& demo_name(Eigen::Index i) const { return demo(i).dmp.name; }
  /// index().median_spacing(), computed once when preparing.
  double median_spacing() const { return median_spacing_; }
  /// kDefaultBandwidthFactor times the median query spacing (scaled units). Throws DataError
  /// for a database with fewer than two distinct queries.
  double default_bandwidth() const;
  /// The demo the others were aligned to (PrepareOptions::align = dtw), -1 without alignment:
  /// the one whose query is nearest the mean of the (scaled) queries, the lowest index among
  /// equals.
  Eigen::Index reference() const { return reference_; }
  /// True when the demos' DMP rollouts were kept when preparing (see max_dense_bytes).
  bool keeps_rollouts() const { return keeps_rollouts_; }
  /// Demo i's DMP rollout: the kept one, or integrated into `scratch` and returned.
  const Rollout& rollout_of(Eigen::Index i, Rollout& scratch) const;

 private:
  /// What the preparation gathers from the demos until it ends (prepared_database.cpp).
  struct Build;
  /// The preparation of demos held in a database.
  void prepare_held(const Database& db);
  /// Checks demo's query against the first demo's; adds its dense rollout to build's bytes.
  void check_demo(const Trajectory& demo, Build& build) const;
  /// Raises build's N to the one demo needs (options_.fit.basis_search).
  void widen_basis(const Trajectory& demo, Build& build) const;
  /// Fixes options_.fit at build's N, the largest the demos need.
  void fix_basis(const Build& build);
  /// Prepares demo (fit, phases, weights, right-hand side) and appends it to demos_.
  void add_demo(const Trajectory& demo, Build& build);
  /// The rollouts (when they fit in max_dense_bytes), the queries and their index.
  void finish(const Build& build);
  /// The demos aligned to the reference (PrepareOptions::align); sets reference_ and warps_.
  Database align_demos(const Database& db);
  /// `demo` aligned to `ref` (from its DTW match `map`, or computed when null) and its warp.
  Trajectory align(const Trajectory& ref, const Trajectory& demo, const Eigen::VectorXd* map,
                   Eigen::VectorXd& warp) const;
  /// The DemoSource preparation with alignment.
  void prepare_aligned(const DemoSource& source);
  /// Integrate `dmp` from 0 to tau at dt as rollout() does, into `out`.
  static void integrate(const CartesianDmp& dmp, double dt, Rollout& out);

  PrepareOptions options_;
  std::string where_;
  std::vector<Demo> demos_;
  Eigen::MatrixXd queries_;  ///< (D x M)
  lwr::QueryIndex index_;
  double median_spacing_ = 0.0;
  bool keeps_rollouts_ = false;
  Eigen::Index reference_ = -1;
  std::vector<Eigen::VectorXd> warps_;  ///< align_demos' warps until the demos hold them
};

}  // namespace cdmp
