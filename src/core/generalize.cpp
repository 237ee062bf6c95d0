#include "cdmp/generalize.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "cdmp/alignment.hpp"
#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/min_jerk.hpp"
#include "cdmp/rollout.hpp"
#include "format_vector.hpp"

namespace cdmp {

namespace {

// Sampling [0, tau] at servo rate: a step count within this fraction of an integer is taken as
// that integer, so tau = 2 s at 1 ms gives 2000 steps and not 2001 from rounding.
constexpr double kStepCountSlack = 1e-9;

// The window at the end in which the re-fit's data is brought to rest at the goal: 3 % of tau
// (within the blend window). A minimum-jerk movement has 1e-4 of its travel left in its last
// 3 %, so the pull ahead costs far less than the fit errors; a shorter pull is steeper, and the
// re-fitted DMP then strays further from its goal after tau (test_generalize.cpp).
constexpr double kRestFraction = 0.03;

// Length of the stretch at rest appended to the re-fit's data, as a fraction of tau: phases down
// to exp(-1.5 alpha_x), well past the last kernel's center exp(-alpha_x).
constexpr double kRestExtension = 0.5;

// The time grid of the generalized movement at servo rate over [0, tau], at least 3 steps.
Eigen::VectorXd servo_grid(double tau, double servo_dt) {
  const auto steps =
      static_cast<Eigen::Index>(std::max(3.0, std::ceil(tau / servo_dt - kStepCountSlack)));
  return Eigen::VectorXd::LinSpaced(steps + 1, 0.0, tau);
}

// The largest spread limit of the mean on S^3 (MeanOptions::max_spread): no limit.
constexpr double kPi = 3.141592653589793;

// The stages of one query, in the order generalize() runs them.

using detail::format_vector;

// The demos a query sees (Eq. 17) and the nearest of them (Eq. 15).
struct Selection {
  double h = 0.0;                  // the bandwidth used
  std::vector<lwr::Neighbour> nb;  // K > 0, sorted by demo index
  std::size_t nearest = 0;         // the position in nb of demo k
};

void check_query(const PreparedDatabase& db, const Eigen::VectorXd& query,
                 const GeneralizeOptions& options) {
  if (!(options.servo_dt > 0.0)) throw UsageError("the servo time step must be > 0");
  if (!(options.blend_fraction > 0.0 && options.blend_fraction <= 0.5)) {
    throw UsageError(
        fmt::format("the blend fraction must lie in (0, 0.5], got {}", options.blend_fraction));
  }
  if (!(options.start_fade > 0.0 && options.start_fade <= 1.0)) {
    throw UsageError(fmt::format("the start fade must lie in (0, 1], got {}", options.start_fade));
  }
  if (!(options.mean.max_spread >= 0.0 && options.mean.max_spread <= kPi)) {
    throw UsageError(
        fmt::format("the spread limit of the mean on S^3 must lie in [0, pi] rad, got {}",
                    options.mean.max_spread));
  }
  if ((options.start_position && !options.start_position->allFinite()) ||
      (options.start_orientation && !options.start_orientation->coeffs().allFinite())) {
    throw UsageError("the start pose is not finite");
  }
  if (query.size() != db.dim()) {
    throw DataError(db.where(),
                    fmt::format("the query {} has {} dimension{} but the database's "
                                "queries have {}: give {} value{} per query",
                                format_vector(query), query.size(), query.size() == 1 ? "" : "s",
                                db.dim(), db.dim(), db.dim() == 1 ? "" : "s"));
  }
}

// Every demo but `exclude`, for a model that regresses over all of them (lwr::uses_all_demos);
// the weight 1 / (1 + d / h) > 0 only orders them by distance (the nearest, Eq. 15).
std::vector<lwr::Neighbour> all_demos(const PreparedDatabase& db, const Eigen::VectorXd& query,
                                      double h, Eigen::Index exclude) {
  std::vector<lwr::Neighbour> out;
  for (lwr::Neighbour& n : db.index().within(query, std::numeric_limits<double>::infinity())) {
    if (n.index == exclude) continue;
    n.weight = 1.0 / (1.0 + n.distance / h);
    out.push_back(n);
  }
  return out;
}

Selection select_neighbours(const PreparedDatabase& db, const Eigen::VectorXd& query,
                            const GeneralizeOptions& options, Eigen::Index exclude) {
  Selection s;
  s.h = options.bandwidth > 0.0 ? options.bandwidth : db.default_bandwidth();
  s.nb = lwr::uses_all_demos(options.local_model)
             ? all_demos(db, query, s.h, exclude)
             : db.index().kernel_weights(query, s.h, exclude);  // Eq. 17
  if (s.nb.empty()) {
    throw DataError(db.where(), fmt::format("no demo lies within the bandwidth {:g} of query {}: "
                                            "use a larger --bandwidth or a query inside the "
                                            "database",
                                            s.h, format_vector(query)));
  }
  // Eq. 15: the nearest demo is the one of largest kernel weight (smallest distance).
  for (std::size_t i = 1; i < s.nb.size(); ++i) {
    if (s.nb[i].weight > s.nb[s.nearest].weight) s.nearest = i;
  }
  return s;
}

// The columns of neighbour_outputs.
constexpr Eigen::Index kGoalPosition = 4;      // goal_p, 3 columns
constexpr Eigen::Index kGoalOrientation = 10;  // goal_o as a rotation vector, 3 columns

// Per neighbour (rows, in the order of sel.nb) the quantities whose likelihood fits a model's
// hyperparameters (lwr::LocalQuery::outputs): tau, p0 (3), goal_p (3), and the start and goal
// orientations as rotation vectors (full angle, world frame) from the nearest demo's, 13 in all.
Eigen::MatrixXd neighbour_outputs(const PreparedDatabase& db, const Selection& sel) {
  const CartesianDmp& k = db.demo_dmp(sel.nb[sel.nearest].index);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(sel.nb.size()), 13);
  for (std::size_t i = 0; i < sel.nb.size(); ++i) {
    const CartesianDmp& d = db.demo_dmp(sel.nb[i].index);
    const auto row = static_cast<Eigen::Index>(i);
    out(row, 0) = d.tau;
    out.block<1, 3>(row, 1) = d.p0.transpose();
    out.block<1, 3>(row, kGoalPosition) = d.goal_p.transpose();
    out.block<1, 3>(row, 7) = (2.0 * log_difference(d.q0, k.q0)).transpose();
    out.block<1, 3>(row, kGoalOrientation) = (2.0 * log_difference(d.goal_o, k.goal_o)).transpose();
  }
  return out;
}

// The predictive standard deviation of the 3 columns from `first` of `outputs`, from the variance
// of a standardized quantity: sqrt(variance * sum of the columns' variances over the demos), in
// the columns' units (m, or rad of rotation).
double goal_std(const Eigen::MatrixXd& outputs, Eigen::Index first, double variance) {
  const Eigen::MatrixXd block = outputs.middleCols(first, 3);
  const Eigen::RowVectorXd mean = block.colwise().mean();
  const double spread = (block.rowwise() - mean).squaredNorm() / static_cast<double>(block.rows());
  return std::sqrt(variance * spread);
}

// The generalized DMP's scalars and end points from the coefficients cs: tau (Eq. 29), goal
// position (Eq. 28), start position and velocities likewise, start and goal orientation by the
// mean on S^3 (Eqs. 30, 31). Its basis is the nearest demo's; its weights are left empty.
CartesianDmp generalized_parameters(const PreparedDatabase& db, const Selection& sel,
                                    const Eigen::VectorXd& cs, const Eigen::VectorXd& query,
                                    const std::string& name, const lwr::MeanOptions& mean,
                                    double& spread) {
  CartesianDmp out;
  out.name = name;
  out.query = query;
  out.constants = db.options().fit.constants;
  out.formulation = db.options().fit.formulation;
  out.basis = db.demo_dmp(sel.nb[sel.nearest].index).basis;
  out.tau = 0.0;
  out.p0.setZero();
  out.v0.setZero();
  out.goal_p.setZero();
  out.omega0_world.setZero();
  std::vector<Quat> q0s, goals;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < sel.nb.size(); ++i) {
    const CartesianDmp& d = db.demo_dmp(sel.nb[i].index);
    const double c = cs(static_cast<Eigen::Index>(i));
    out.tau += c * d.tau;        // Eq. 29
    out.goal_p += c * d.goal_p;  // Eq. 28
    out.p0 += c * d.p0;          // the start, likewise: the weighted mean of the starts
    out.v0 += c * d.v0;
    out.omega0_world += c * d.omega0_world;
    q0s.push_back(d.q0);
    goals.push_back(d.goal_o);
    names.push_back(d.name);
  }
  if (!(out.tau > 0.0)) {
    throw DataError(db.where(), fmt::format("the generalized duration at query {} is {:g} s, not "
                                            "positive: the local model extrapolates too far; use "
                                            "--local-model constant or a query inside the "
                                            "database",
                                            format_vector(query), out.tau));
  }
  double spread_goal = 0.0;
  out.q0 = lwr::sphere_mean(q0s, cs, mean, "start orientation", names, &spread);
  out.goal_o =
      lwr::sphere_mean(goals, cs, mean, "goal orientation", names, &spread_goal);  // Eq. 30
  spread = std::max(spread, spread_goal);
  if (qdot(out.goal_o, out.q0) < 0.0) out.goal_o.coeffs() = -out.goal_o.coeffs();
  return out;
}

// Shapes: one pooled weighted least-squares fit over every contributing demo (Eq. 22's form,
// Ude 2010), of the position forcing targets (each with its own tau and goal) and of the
// orientation method's targets at every demo's own phases (Eq. 20), by the coefficient model.
// Both share X_i^T W_i X_i, formed here from the same rows (the kernels within 1e-12 of the
// largest, as in the fit) as the orientation's right-hand side: position in columns 0-2, the
// orientation method's targets (if any) in 3-5. The targets are kept in the diagnostics.
Eigen::MatrixXd pooled_shapes(const OrientationQuery& q, const OrientationMethod& method,
                              const lwr::CoefficientModel& model, const lwr::LocalQuery& local,
                              GeneralizeDiagnostics* diagnostics) {
  const std::vector<lwr::Neighbour>& nb = q.neighbours;
  const bool targets = method.targets != nullptr;
  const Basis& basis = q.out.basis;
  const Eigen::Index nbasis = basis.size();
  Eigen::VectorXd phi(nbasis);
  std::vector<lwr::NormalEquations> eqs(nb.size());
  std::vector<const lwr::NormalEquations*> eq_ptr;
  if (diagnostics) diagnostics->differences.assign(targets ? nb.size() : 0, {});
  for (std::size_t i = 0; i < nb.size(); ++i) {
    const PreparedDatabase::Demo& d = q.db.demo(nb[i].index);
    MatrixX3 ys = targets ? method.targets(q, i) : MatrixX3();
    lwr::NormalEquations& e = eqs[i];
    e.gram = Eigen::MatrixXd::Zero(nbasis, nbasis);
    e.rhs.resize(nbasis, targets ? 6 : 3);
    e.rhs.leftCols(3) = d.rhs_p;
    if (targets) e.rhs.rightCols(3).setZero();
    for (Eigen::Index j = 0; j < d.ts.size(); ++j) {
      const Basis::KernelRange r = basis.active_regressors(d.xs(j), phi);
      const auto row = phi.segment(r.first, r.count);
      const double w = d.sample_w(j);
      for (Eigen::Index a = r.first; a < r.first + r.count; ++a) {  // lower triangle
        const double wa = w * phi(a);
        for (Eigen::Index b = a; b < r.first + r.count; ++b) e.gram(b, a) += wa * phi(b);
      }
      if (targets) e.rhs.block(r.first, 3, r.count, 3).noalias() += (w * row) * ys.row(j);
    }
    e.gram.triangularView<Eigen::StrictlyUpper>() = e.gram.transpose();
    eq_ptr.push_back(&e);
    if (diagnostics && targets) diagnostics->differences[i] = {d.ts, d.xs, std::move(ys)};
  }
  return model.pooled_fit(local, eq_ptr);  // Eq. 22
}

// The blend of the sampled orientation (its end already blended by the orientation method) into
// the generalized start and to rest at the generalized goal: the re-fit's data.
void blend_start_and_rest(const CartesianDmp& out, const Eigen::VectorXd& ts, double window,
                          std::vector<Quat>& blended) {
  // A constant rotation fading out over the first part moves the sampled start onto the
  // generalized one and keeps the shape and the start velocity. (Where the weight is 0 the
  // rotation is the identity, exactly, and skipped.)
  const Eigen::Vector3d e0 = log_difference(out.q0, blended.front());
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const double fade = 1.0 - min_jerk(ts(j) / window);
    if (fade != 0.0) blended[ju] = qexp(fade * e0) * blended[ju];
    blended[ju].normalize();
  }
  // Finally the end is brought to rest: the nearest demo's DMP, and with it Eq. 26, is still
  // creeping towards its goal at tau (a DMP rollout reaches its goal only asymptotically), and
  // that velocity, times alpha_z tau in the forcing targets, would drive the re-fitted DMP on
  // after tau. Moving the last samples along the geodesic to the goal with a quintic weight puts
  // the target exactly at the goal with zero velocity and acceleration at tau, as a recorded
  // demonstration ends. The window is short because it pulls the trajectory ahead of where it
  // would be by the motion still left in it. (A weight of 0 leaves a sample as it is, exactly.)
  const double rest = std::min(kRestFraction * out.tau, window);
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const double pull = min_jerk((ts(j) - (out.tau - rest)) / rest);
    if (pull != 0.0) blended[ju] = slerp(blended[ju], out.goal_o, pull);
  }
  blended.front() = out.q0;
  blended.back() = out.goal_o;
  make_sign_continuous(blended);
}

// Re-fit a fresh orientation DMP with the generalized tau and goal (Sec. IV-B, [4]) by the fit of
// cdmp-fit (fit_orientation, on the servo grid of step dt), on the blended trajectory at ts
// followed by a stretch at rest at the goal. Fitted on [0, tau] only,
// the forcing term would be pinned to zero at x(tau) alone and left free below it, where the last
// kernel extrapolates it (f ~ w_N x) and drives the DMP away from its goal after tau; the samples
// at rest (forcing target exactly 0) fix it there too.
void refit(const PreparedDatabase& db, const Eigen::VectorXd& ts, const std::vector<Quat>& blended,
           CartesianDmp& out) {
  const Eigen::Index steps = ts.size() - 1;
  const Eigen::Index rest_steps =
      static_cast<Eigen::Index>(std::ceil(kRestExtension * static_cast<double>(steps)));
  const double dt = out.tau / static_cast<double>(steps);
  Eigen::VectorXd target_ts(ts.size() + rest_steps);
  target_ts << ts, Eigen::VectorXd::LinSpaced(rest_steps, out.tau + dt,
                                              out.tau + static_cast<double>(rest_steps) * dt);
  out.weights_o = fit_orientation(out, target_ts, blended, dt, db.options().fit.ridge);
}

// The weight of the start offset at time t (GeneralizeOptions::start_position): 1 at the start,
// falling to 0 at `fade` s with the minimum-jerk scaling, so that its first and second derivatives
// vanish at both ends; and those derivatives, for the position's velocity and acceleration.
struct StartFade {
  double fade = 0.0;  // s
  double w(double t) const { return 1.0 - min_jerk(t / fade); }
  double dw(double t) const { return -min_jerk_d1(t / fade) / fade; }
  double ddw(double t) const { return -min_jerk_d2(t / fade) / (fade * fade); }
};

// The orientation offset between the actual start and the generalized one, fading out over the
// re-fit's data: blended[j] <- qexp(w(t_j) e) blended[j], e = qlog_short(q_start * conj(q0)).
void adapt_start_orientation(const Quat& start, const StartFade& fade, const Eigen::VectorXd& ts,
                             CartesianDmp& out, std::vector<Quat>& blended) {
  const Quat q_start =
      qdot(start, out.q0) < 0.0 ? Quat(-start.normalized().coeffs()) : start.normalized();
  const Eigen::Vector3d e = log_difference(q_start, out.q0);
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const double w = fade.w(ts(j));
    if (w != 0.0) blended[ju] = (qexp(w * e) * blended[ju]).normalized();
  }
  // The start as given (its sign too); the goal in its hemisphere, as generalized_parameters
  // puts it in the generalized start's.
  out.q0 = start.normalized();
  if (qdot(out.goal_o, out.q0) < 0.0) out.goal_o.coeffs() = -out.goal_o.coeffs();
  blended.front() = out.q0;
  make_sign_continuous(blended);
}

// The re-timing of the generalized shape by the generalized warp (PrepareOptions::align = dtw):
// the neighbours' warps (Demo::warp, aligned share u -> own share w_i(u)) combined with the
// coefficients of the shapes and tau (the same linear combination as Eqs. 28-29), w(u) =
// sum_i c_i w_i(u). The generalized shape is at aligned time tau u; the generalized movement
// reaches it at time tau w(u), so that a sample at time t shows the shape at tau w^-1(t / tau).
// Regressing the whole warp is the project's own construction: the methods it builds on (Ude et
// al. 2010; Forte et al. 2012) regress only the duration tau and compare the demos at equal phase.
class Retiming {
 public:
  Retiming(const PreparedDatabase& db, const std::vector<lwr::Neighbour>& nb,
           const Eigen::VectorXd& cs, double tau)
      : tau_(tau), ws_(Eigen::VectorXd::Zero(PreparedDatabase::kWarpSamples)) {
    for (std::size_t i = 0; i < nb.size(); ++i) {
      ws_ += cs(static_cast<Eigen::Index>(i)) * db.demo(nb[i].index).warp;
    }
    // From 0 to 1 with its local slopes within DTW's own under the slope constraint P = 1,
    // [1/2, 2] (a model that extrapolates, with negative coefficients, may bend it back or make
    // it steep, and the inverse of a steep stretch would jump through the shape in a step): the
    // steps clamped to those slopes and scaled to sum to 1, a few times over.
    const Eigen::Index last = ws_.size() - 1;
    const double unit = 1.0 / static_cast<double>(last);
    Eigen::VectorXd steps = ws_.tail(last) - ws_.head(last);
    for (int pass = 0; pass < kSlopePasses; ++pass) {
      steps = steps.cwiseMax(kMinSlope * unit).cwiseMin(kMaxSlope * unit);
      steps /= steps.sum();
    }
    ws_(0) = 0.0;
    for (Eigen::Index k = 1; k <= last; ++k) ws_(k) = ws_(k - 1) + steps(k - 1);
    ws_(last) = 1.0;
  }
  /// The aligned time tau w^-1(t / tau) of time t (s); t itself from tau on (the stretch at rest).
  double aligned(double t) const {
    const double v = t / tau_;
    if (!(v > 0.0)) return 0.0;
    if (v >= 1.0) return t;
    const Eigen::Index last = ws_.size() - 1;
    const auto* it = std::upper_bound(ws_.data(), ws_.data() + last + 1, v);
    const Eigen::Index hi = std::clamp<Eigen::Index>(it - ws_.data(), 1, last), lo = hi - 1;
    const double f = (v - ws_(lo)) / (ws_(hi) - ws_(lo));
    return tau_ * (static_cast<double>(lo) + f) / static_cast<double>(last);
  }

 private:
  static constexpr double kMinSlope = 0.5;
  static constexpr double kMaxSlope = 2.0;
  static constexpr int kSlopePasses = 4;
  double tau_;
  Eigen::VectorXd ws_;  // w(u_k), u_k = k / (kWarpSamples - 1)
};

// The re-fit's orientation data (at the servo grid ts, step tau / (T - 1)) re-timed: sample j
// becomes the data at aligned time r.aligned(ts(j)), by SLERP between its neighbours.
void retime_orientation(const Retiming& r, const Eigen::VectorXd& ts, std::vector<Quat>& qs) {
  const Eigen::Index last = ts.size() - 1;
  const double h = ts(last) / static_cast<double>(last);
  std::vector<Quat> out(qs.size());
  for (Eigen::Index j = 0; j <= last; ++j) {
    const double x = r.aligned(ts(j)) / h;
    const Eigen::Index lo = std::clamp<Eigen::Index>(static_cast<Eigen::Index>(x), 0, last - 1);
    const auto l = static_cast<std::size_t>(lo);
    out[static_cast<std::size_t>(j)] =
        slerp(qs[l], qs[l + 1], std::clamp(x - static_cast<double>(lo), 0.0, 1.0));
  }
  out.front() = qs.front();
  out.back() = qs.back();
  qs = std::move(out);
  make_sign_continuous(qs);
}

// The generalized position run and re-timed (Retiming) with its derivatives estimated again. The
// run's last step is shortened to end at its end time and may be tiny, which would blow up the
// finite differences: a last sample less than half a step after the one before is dropped.
void retime_position(const Retiming& r, Trajectory& moved) {
  Eigen::Index n = moved.size();
  if (n > 4 && moved.ts(n - 1) - moved.ts(n - 2) < 0.5 * (moved.ts(n - 2) - moved.ts(n - 3))) --n;
  Trajectory timed;
  timed.ts = moved.ts.head(n);
  timed.ps.resize(n, 3);
  for (Eigen::Index j = 0; j < n; ++j) {
    Quat q;
    Eigen::Vector3d p;
    pose_at(moved, r.aligned(moved.ts(j)), q, p);
    timed.ps.row(j) = p.transpose();
  }
  timed.vs = first_derivative(timed.ts, timed.ps);
  timed.as = second_derivative(timed.ts, timed.ps);
  moved = std::move(timed);
}

// The run of the generalized position brought to rest at the generalized goal, as the orientation's
// re-fit data is (blend_start_and_rest): the DMP of the pooled Eq. 22 weights was fitted on
// [0, tau] only and strays after tau (about 1 cm on the valve stand-in), and a re-fit against
// out.goal_p would turn that offset at phases near 0 into forcing targets that only huge weights
// can meet (a re-timed valve generalization then left its goal by 0.3 m after tau).
// p <- p + m(t) (g - p), m rising from 0 to 1 over the last kRestFraction of tau, with the
// derivatives of the product.
void bring_position_to_rest(const CartesianDmp& out, Trajectory& moved) {
  const double rest = kRestFraction * out.tau;
  for (Eigen::Index j = 0; j < moved.size(); ++j) {
    const double u = (moved.ts(j) - (out.tau - rest)) / rest;
    if (u <= 0.0) continue;
    const double m = min_jerk(u), dm = min_jerk_d1(u) / rest, ddm = min_jerk_d2(u) / (rest * rest);
    const Eigen::RowVector3d gap = out.goal_p.transpose() - moved.ps.row(j);
    const Eigen::RowVector3d v = moved.vs->row(j), a = moved.as->row(j);
    moved.ps.row(j) += m * gap;
    moved.vs->row(j) = (1.0 - m) * v + dm * gap;
    moved.as->row(j) = (1.0 - m) * a - 2.0 * dm * v + ddm * gap;
  }
}

// The position re-fitted to a changed trajectory: the generalized DMP's position is run (to the
// end of the re-fit's stretch at rest) and brought to rest at its goal, re-timed when `retiming`
// is given, the start offset
// w(t) (p_start - p0) and its derivatives added when `start` is given (the offset fading out),
// and the position weights re-fitted to the forcing targets of the result (cdmp/fit.hpp) as
// fit() fits a demonstration.
void refit_position(const PreparedDatabase& db, const std::optional<Eigen::Vector3d>& start,
                    const StartFade& fade, const Retiming* retiming, double servo_dt,
                    CartesianDmp& out) {
  RunOptions run;
  run.dt = servo_dt;
  run.end_time = (1.0 + kRestExtension) * out.tau;
  Trajectory moved = rollout(out, run);
  bring_position_to_rest(out, moved);
  if (retiming) retime_position(*retiming, moved);
  if (start) {
    const Eigen::Vector3d offset = *start - out.p0;
    for (Eigen::Index j = 0; j < moved.ts.size(); ++j) {
      const double t = moved.ts(j);
      moved.ps.row(j) += fade.w(t) * offset.transpose();
      moved.vs->row(j) += fade.dw(t) * offset.transpose();
      moved.as->row(j) += fade.ddw(t) * offset.transpose();
    }
    out.p0 = *start;
  }
  const FitOptions& fit = db.options().fit;
  const MatrixX3 targets =
      position_forcing_targets(moved, out.tau, out.goal_p, out.constants, out.formulation);
  out.weights_p = solve_weights(sample_phases(moved.ts, out.tau, out.constants.alpha_x), targets,
                                Eigen::VectorXd::Ones(moved.ts.size()), out.basis, fit.ridge);
}

}  // namespace

CartesianDmp generalize(const PreparedDatabase& db, const Eigen::VectorXd& query,
                        const GeneralizeOptions& options, const std::string& name,
                        Eigen::Index exclude, GeneralizeDiagnostics* diagnostics) {
  check_query(db, query, options);
  const Selection sel = select_neighbours(db, query, options, exclude);
  const std::unique_ptr<lwr::CoefficientModel> model =
      lwr::make_coefficient_model(options.local_model);
  const Eigen::MatrixXd outputs = neighbour_outputs(db, sel);
  lwr::LocalQuery local{sel.nb, db.queries(), query, db.index().scale(), sel.h, &outputs};
  const lwr::Coefficients coefficients = model->coefficients(local);
  const Eigen::VectorXd& cs = coefficients.c;
  local.coefficients = &cs;
  double spread = 0.0;
  CartesianDmp out = generalized_parameters(db, sel, cs, query, name, options.mean, spread);

  // The nearest demo's DMP q_k(x) (Eqs. 16, 19), read at equal phase.
  PreparedDatabase::Rollout scratch_k;
  const PreparedDatabase::Rollout& rollout_k = db.rollout_of(sel.nb[sel.nearest].index, scratch_k);
  const Eigen::VectorXd ts = servo_grid(out.tau, options.servo_dt);
  const double window = options.blend_fraction * out.tau;
  const OrientationQuery oq{db, sel.nb, cs, sel.nearest, rollout_k, out, ts, window};
  const OrientationMethod& method = orientation_method(options.method);

  const Eigen::MatrixXd shapes = pooled_shapes(oq, method, *model, local, diagnostics);
  out.weights_p = shapes.leftCols(3);
  OrientationSamples samples = method.sample(oq, shapes.rightCols(shapes.cols() - 3));
  std::vector<Quat> blended = std::move(samples.blended);
  blend_start_and_rest(out, ts, window, blended);
  const StartFade fade{options.start_fade * out.tau};
  if (options.start_orientation) {
    adapt_start_orientation(*options.start_orientation, fade, ts, out, blended);
  }
  std::optional<Retiming> retiming;
  if (db.options().align == TimeAlignment::dtw) {
    retiming.emplace(db, sel.nb, cs, out.tau);
    retime_orientation(*retiming, ts, blended);
  }
  refit(db, ts, blended, out);
  if (options.start_position || retiming) {
    refit_position(db, options.start_position, fade, retiming ? &*retiming : nullptr,
                   options.servo_dt, out);
  }

  if (diagnostics) {
    if (coefficients.variance) {
      diagnostics->goal_std_position_m = goal_std(outputs, kGoalPosition, *coefficients.variance);
      diagnostics->goal_std_orientation_rad =
          goal_std(outputs, kGoalOrientation, *coefficients.variance);
    }
    diagnostics->orientation_spread = spread;
    diagnostics->bandwidth = sel.h;
    diagnostics->neighbours = sel.nb;
    diagnostics->coefficients = cs;
    diagnostics->nearest = sel.nb[sel.nearest].index;
    diagnostics->ts = ts;
    diagnostics->qs = std::move(samples.qs);
    diagnostics->qs_blended = std::move(blended);
    diagnostics->rs = std::move(samples.rs);
  }
  return out;
}

Quat start_orientation_of(const Eigen::Vector4d& wxyz, const std::string& place) {
  const double tolerance = ValidationOptions{}.norm_tolerance;
  if (!wxyz.allFinite() || !(std::abs(wxyz.norm() - 1.0) <= tolerance)) {
    throw DataError(place, fmt::format("the start orientation ({}) is not a unit quaternion "
                                       "(norm {:.6g})",
                                       fmt::join(wxyz.data(), wxyz.data() + 4, ","), wxyz.norm()));
  }
  return quat_from_wxyz(wxyz.normalized());
}

}  // namespace cdmp
