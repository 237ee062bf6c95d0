#include "cdmp/generalize.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdmp/compare.hpp"
#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "cdmp/rollout.hpp"
#include "least_squares.hpp"

namespace cdmp {

namespace {

// Sampling [0, tau] at servo rate: a step count within this fraction of an integer is taken as
// that integer, so tau = 2 s at 1 ms gives 2000 steps and not 2001 from rounding.
constexpr double kStepCountSlack = 1e-9;

// The window at the end in which the re-fit's data is brought to rest at the goal, as a share of
// the blend window: 0.3 of the default 10 % of tau. A minimum-jerk movement has 1e-4 of its
// travel left in its last 3 %, so the pull ahead costs far less than the fit errors.
constexpr double kRestShareOfBlend = 0.3;

// Length of the stretch at rest appended to the re-fit's data, as a fraction of tau: phases down
// to exp(-1.5 alpha_x), well past the last kernel's center exp(-alpha_x).
constexpr double kRestExtension = 0.5;

// The quintic smoothstep 10u^3 - 15u^4 + 6u^5 on [0, 1]: first and second derivatives vanish at
// both ends, so a blend weighted by it adds no velocity or acceleration where it starts or ends.
double smoothstep5(double u) {
  const double v = std::clamp(u, 0.0, 1.0);
  return v * v * v * (10.0 + v * (-15.0 + 6.0 * v));
}

std::string format_query(const Eigen::VectorXd& q) {
  std::string out;
  for (Eigen::Index i = 0; i < q.size(); ++i) out += fmt::format("{}{:g}", i ? "," : "", q(i));
  return out;
}

// Trapezoid weights of the samples, normalized to sum to 1: each sample's share of the duration.
Eigen::VectorXd duration_shares(const Eigen::VectorXd& ts) {
  const Eigen::Index n = ts.size();
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  const double duration = ts(n - 1) - ts(0);  // > 0: validated time stamps increase
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const double half = 0.5 * (ts(j + 1) - ts(j)) / duration;
    w(j) += half;
    w(j + 1) += half;
  }
  return w;
}

// X^T W Y (N x C) over the regressor rows of Eq. 25 at phases xs, each row over the kernels within
// 1e-12 of the largest only (Basis::active_regressors: N * 1e-12 relative at most).
Eigen::MatrixXd weighted_rhs(const Basis& basis, const Eigen::VectorXd& xs,
                             const Eigen::VectorXd& ws, const MatrixX3& ys) {
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(basis.size(), 3);
  Eigen::VectorXd phi(basis.size());
  for (Eigen::Index j = 0; j < xs.size(); ++j) {
    const Basis::KernelRange k = basis.active_regressors(xs(j), phi);
    rhs.middleRows(k.first, k.count).noalias() +=
        (ws(j) * phi.segment(k.first, k.count)) * ys.row(j);
  }
  return rhs;
}

}  // namespace

PreparedDatabase::PreparedDatabase(const Database& db, const PrepareOptions& options,
                                   const std::string& where)
    : options_(options), where_(where) {
  if (db.empty()) throw DataError(where, "the database holds no demonstrations");
  if (!(options.dense_dt > 0.0)) throw UsageError("the dense time step must be > 0");
  const Eigen::Index dims = db.front().query.size();
  double dense_bytes = 0.0;
  // A CSV file without a demo column holds one unnamed demo: say so instead of "demo  has".
  const auto label = [](const Trajectory& demo) {
    return demo.name.empty() ? std::string("the unnamed demo") : "demo " + demo.name;
  };
  for (const Trajectory& demo : db) {
    if (demo.query.size() == 0) {
      throw DataError(where,
                      fmt::format("{} has no query: give every demo a query "
                                  "(an HDF5 query attribute, query columns or --query-table)",
                                  label(demo)));
    }
    if (demo.query.size() != dims) {
      throw DataError(where, fmt::format("demo {} has a {}-D query but demo {} a {}-D one: all "
                                         "queries must have the same dimension",
                                         demo.name, demo.query.size(), db.front().name, dims));
    }
    dense_bytes += (demo.duration() / options.dense_dt + 2.0) *
                   (sizeof(Quat) + sizeof(Eigen::Vector3d) + sizeof(double));
  }
  keeps_rollouts_ = dense_bytes <= static_cast<double>(options.max_dense_bytes);
  queries_.resize(dims, static_cast<Eigen::Index>(db.size()));
  demos_.reserve(db.size());
  const DmpConstants& constants = options.fit.constants;
  for (std::size_t i = 0; i < db.size(); ++i) {
    const Trajectory& raw = db[i];
    queries_.col(static_cast<Eigen::Index>(i)) = raw.query;
    Demo d;
    // Smoothing and derivative estimation once: the prepared demo records every derivative, so
    // fitting it with them kept gives the DMP that fit(raw) would give. A demo that cannot be
    // fitted is named with the database it is in.
    Trajectory prepared;
    try {
      prepared = prepare_demo(raw, options.fit);
      FitOptions again = options.fit;
      again.smoothing.enabled = false;
      again.use_recorded_derivatives = true;
      d.dmp = fit(prepared, again);
    } catch (const DataError& e) {
      throw DataError(where, e.what());
    }
    d.xs = sample_phases(prepared.ts, d.dmp.tau, constants.alpha_x);  // Eq. 20
    d.sample_w = options.weighting == SampleWeighting::duration
                     ? duration_shares(prepared.ts)
                     : Eigen::VectorXd::Ones(prepared.size());
    // Position forcing targets with the demo's own tau and goal (Ude 2010), for Eq. 22.
    const MatrixX3 targets = position_forcing_targets(prepared, d.dmp.tau, d.dmp.goal_p, constants);
    d.rhs_p = weighted_rhs(d.dmp.basis, d.xs, d.sample_w, targets);
    d.ts = prepared.ts.array() - prepared.ts(0);
    d.qs = std::move(prepared.qs);
    // rollout() refuses a dense_dt at which its integration is unstable: one step of it checks
    // this now, whether the whole rollout is kept or integrated per query.
    RunOptions check;
    check.dt = options.dense_dt;
    check.end_time = std::min(options.dense_dt, d.dmp.tau);
    rollout(d.dmp, check);
    if (keeps_rollouts_) integrate(d.dmp, options.dense_dt, d.rollout);
    demos_.push_back(std::move(d));
  }
  index_ = lwr::QueryIndex(queries_, options.query_scale);
  median_spacing_ = index_.median_spacing();
}

void PreparedDatabase::integrate(const CartesianDmp& dmp, double dt, Rollout& out) {
  // The loop of rollout() (same runner, same steps, the last one shortened to end at tau),
  // keeping only what q_k(x) needs.
  DmpRunner runner(dmp);
  const auto expected = static_cast<std::size_t>(dmp.tau / dt) + 2;
  std::vector<double> ts;
  ts.reserve(expected);
  out.qs.clear();
  out.qs.reserve(expected);
  out.dt = dt;
  for (;;) {
    ts.push_back(runner.state().t);
    out.qs.push_back(runner.state().q);
    const double h = step_towards(runner.state().t, dmp.tau, dt);
    if (h == 0.0) break;
    runner.step(h);
  }
  out.ts = Eigen::Map<const Eigen::VectorXd>(ts.data(), static_cast<Eigen::Index>(ts.size()));
  out.steps.resize(out.qs.size() - 1);
  for (std::size_t j = 0; j + 1 < out.qs.size(); ++j) {
    out.steps[j] = log_difference(out.qs[j + 1], out.qs[j]);
  }
}

const PreparedDatabase::Rollout& PreparedDatabase::rollout_of(const Demo& demo,
                                                              Rollout& scratch) const {
  if (keeps_rollouts_) return demo.rollout;
  integrate(demo.dmp, options_.dense_dt, scratch);
  return scratch;
}

double PreparedDatabase::default_bandwidth() const {
  if (!(median_spacing_ > 0.0)) {
    throw DataError(where_,
                    "the demos' queries are not distinct, so no default bandwidth can be "
                    "derived from their spacing: give --bandwidth");
  }
  return kDefaultBandwidthFactor * median_spacing_;
}

Quat PreparedDatabase::Rollout::at(double t) const {
  const Eigen::Index last = ts.size() - 1;
  if (!(t > ts(0))) return qs.front();
  if (t >= ts(last)) return qs.back();
  // ts(j) is j dt up to rounding: start there and step to the interval ts(j) <= t < ts(j + 1),
  // the one a bisection finds.
  Eigen::Index j = std::clamp<Eigen::Index>(static_cast<Eigen::Index>(t / dt), 0, last - 1);
  while (j > 0 && ts(j) > t) --j;
  while (j + 1 < last && ts(j + 1) <= t) ++j;
  const auto ju = static_cast<std::size_t>(j);
  // slerp(qs[j], qs[j + 1], u), with the log of its step computed once.
  return qexp(((t - ts(j)) / (ts(j + 1) - ts(j))) * steps[ju]) * qs[ju];
}

CartesianDmp PreparedDatabase::generalize(const Eigen::VectorXd& query,
                                          const GeneralizeOptions& options, const std::string& name,
                                          Eigen::Index exclude,
                                          GeneralizeDiagnostics* diagnostics) const {
  if (!(options.servo_dt > 0.0)) throw UsageError("the servo time step must be > 0");
  if (!(options.blend_fraction > 0.0 && options.blend_fraction <= 0.5)) {
    throw UsageError(
        fmt::format("the blend fraction must lie in (0, 0.5], got {}", options.blend_fraction));
  }
  if (query.size() != dim()) {
    throw DataError(
        where_, fmt::format("the query {} has {} dimension{} but the database's "
                            "queries have {}: give {} value{} per query",
                            format_query(query), query.size(), query.size() == 1 ? "" : "s", dim(),
                            dim(), dim() == 1 ? "" : "s"));
  }
  const double h = options.bandwidth > 0.0 ? options.bandwidth : default_bandwidth();
  const std::vector<lwr::Neighbour> nb = index_.kernel_weights(query, h, exclude);  // Eq. 17
  if (nb.empty()) {
    throw DataError(where_, fmt::format("no demo lies within the bandwidth {:g} of query {}: use "
                                        "a larger --bandwidth or a query inside the database",
                                        h, format_query(query)));
  }
  const Eigen::VectorXd cs = lwr::local_coefficients(options.local_model, nb, queries_, query);
  const auto n = static_cast<Eigen::Index>(nb.size());
  // Eq. 15: the nearest demo is the one of largest kernel weight (smallest distance).
  std::size_t nearest = 0;
  for (std::size_t i = 1; i < nb.size(); ++i) {
    if (nb[i].weight > nb[nearest].weight) nearest = i;
  }
  const Demo& demo_k = at(nb[nearest].index);

  const CartesianDmp& first = demo_k.dmp;
  CartesianDmp out;
  out.name = name;
  out.query = query;
  out.constants = options_.fit.constants;
  out.basis = first.basis;
  out.tau = 0.0;
  out.p0.setZero();
  out.v0.setZero();
  out.goal_p.setZero();
  out.omega0_world.setZero();
  std::vector<Quat> q0s, goals;
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < n; ++i) {
    const CartesianDmp& d = at(nb[static_cast<std::size_t>(i)].index).dmp;
    out.tau += cs(i) * d.tau;        // Eq. 29
    out.goal_p += cs(i) * d.goal_p;  // Eq. 28
    out.p0 += cs(i) * d.p0;          // the start, likewise (design.md)
    out.v0 += cs(i) * d.v0;
    out.omega0_world += cs(i) * d.omega0_world;
    q0s.push_back(d.q0);
    goals.push_back(d.goal_o);
    names.push_back(d.name);
  }
  if (!(out.tau > 0.0)) {
    throw DataError(where_, fmt::format("the generalized duration at query {} is {:g} s, not "
                                        "positive: the local model extrapolates too far; use "
                                        "--local-model constant or a query inside the database",
                                        format_query(query), out.tau));
  }
  out.q0 = lwr::sphere_mean(q0s, cs, options.mean, "start orientation", names);
  out.goal_o = lwr::sphere_mean(goals, cs, options.mean, "goal orientation", names);  // Eq. 30
  if (qdot(out.goal_o, out.q0) < 0.0) out.goal_o.coeffs() = -out.goal_o.coeffs();

  // The nearest demo's DMP q_k(x) (Eqs. 16, 19), read at equal phase.
  Rollout scratch_k;
  const Rollout& rollout_k = rollout_of(demo_k, scratch_k);
  const bool paper = options.method == GeneralizeMethod::paper;
  const Eigen::Index nbasis = out.basis.size();
  Eigen::VectorXd phi(nbasis);

  // Shapes: one pooled weighted least-squares fit over every contributing demo (Eq. 22's form,
  // Ude 2010), of the position forcing targets (each with its own tau and goal) and, for the
  // paper's method, of the difference vectors r_ij = qlog_short(q_ij * conj(q_k(x_ij))) (Eq. 19,
  // half-angle log) at every demo's own phases (Eq. 20), where q_k is read at time
  // t_ij tau_k / tau_i of its DMP rollout. Both share X_i^T W_i X_i, formed here from the same
  // rows (the kernels within 1e-12 of the largest, as in the fit) as the orientation's
  // right-hand side: position in columns 0-2, orientation in 3-5.
  std::vector<lwr::NormalEquations> eqs(nb.size());
  std::vector<const lwr::NormalEquations*> eq_ptr;
  std::vector<double> ks;
  std::vector<Eigen::VectorXd> zs;
  if (diagnostics) {
    diagnostics->differences.assign(paper ? nb.size() : 0, {});
    diagnostics->rs.resize(0, 3);
  }
  for (std::size_t i = 0; i < nb.size(); ++i) {
    const Demo& d = at(nb[i].index);
    GeneralizeDiagnostics::DemoDifferences* kept =
        diagnostics && paper ? &diagnostics->differences[i] : nullptr;
    if (kept) {
      kept->ts = d.ts;
      kept->xs = d.xs;
      kept->rs.resize(d.ts.size(), 3);
    }
    ks.push_back(nb[i].weight);
    zs.push_back(lwr::local_regressors(options.local_model, queries_.col(nb[i].index), query,
                                       index_.scale(), h));
    lwr::NormalEquations& e = eqs[i];
    e.gram = Eigen::MatrixXd::Zero(nbasis, nbasis);
    e.rhs.resize(nbasis, paper ? 6 : 3);
    e.rhs.leftCols(3) = d.rhs_p;
    if (paper) e.rhs.rightCols(3).setZero();
    const double to_k = demo_k.dmp.tau / d.dmp.tau;
    for (Eigen::Index j = 0; j < d.ts.size(); ++j) {
      const Basis::KernelRange r = out.basis.active_regressors(d.xs(j), phi);
      const auto row = phi.segment(r.first, r.count);
      const double w = d.sample_w(j);
      for (Eigen::Index a = r.first; a < r.first + r.count; ++a) {  // lower triangle
        const double wa = w * phi(a);
        for (Eigen::Index b = a; b < r.first + r.count; ++b) e.gram(b, a) += wa * phi(b);
      }
      if (paper) {
        const Eigen::Vector3d diff = log_difference(d.qs[static_cast<std::size_t>(j)],
                                                    rollout_k.at(d.ts(j) * to_k));  // Eq. 19
        e.rhs.block(r.first, 3, r.count, 3).noalias() += (w * row) * diff.transpose();
        if (kept) kept->rs.row(j) = diff.transpose();
      }
    }
    e.gram.triangularView<Eigen::StrictlyUpper>() = e.gram.transpose();
    eq_ptr.push_back(&e);
  }
  const Eigen::MatrixXd shapes = lwr::pooled_least_squares(eq_ptr, ks, zs);  // Eq. 22
  out.weights_p = shapes.leftCols(3);

  // Orientation shape. Time grid of the generalized movement at servo rate over [0, tau].
  const double alpha_x = options_.fit.constants.alpha_x;
  const auto steps = static_cast<Eigen::Index>(
      std::max(3.0, std::ceil(out.tau / options.servo_dt - kStepCountSlack)));
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(steps + 1, 0.0, out.tau);
  std::vector<Quat> qs(static_cast<std::size_t>(ts.size()));
  std::vector<Quat> blended(qs.size());
  // The blend window at the end (see below) and the weight rising in it.
  const double window = options.blend_fraction * out.tau;
  const auto end_weight = [&](double t) { return smoothstep5((t - (out.tau - window)) / window); };
  if (paper) {
    const auto vs = shapes.rightCols(3);  // (N x 3) v of Eq. 21
    // Eq. 21 makes r(x) proportional to x: at tau (x = exp(-alpha_x)) the fitted r(x) neither
    // equals the difference of the goals nor is at rest, and a DMP re-fitted to it would be
    // driven on after tau. In the last part of [0, tau], r(x) is therefore blended into the
    // constant r_end = qlog_short(g * conj(q_k(tau_k))), so the trajectory ends exactly at the
    // generalized goal and as much at rest as the nearest demo's own DMP.
    const double to_k = demo_k.dmp.tau / out.tau;
    const Eigen::Vector3d r_end = log_difference(out.goal_o, rollout_k.qs.back());
    if (diagnostics) diagnostics->rs.resize(ts.size(), 3);
    for (Eigen::Index j = 0; j < ts.size(); ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const Basis::KernelRange k = out.basis.active_regressors(phase(ts(j), out.tau, alpha_x), phi);
      const Eigen::Vector3d r =
          vs.middleRows(k.first, k.count).transpose() * phi.segment(k.first, k.count);  // Eq. 21
      const Quat q_k = rollout_k.at(ts(j) * to_k);
      qs[ju] = qexp(r) * q_k;  // Eq. 26
      if (diagnostics) diagnostics->rs.row(j) = r.transpose();
      const double m = end_weight(ts(j));
      blended[ju] = m == 0.0 ? qs[ju] : qexp(r + m * (r_end - r)) * q_k;
    }
  } else {
    std::vector<Rollout> scratch(nb.size());
    std::vector<const Rollout*> rollouts;
    for (std::size_t i = 0; i < nb.size(); ++i) {
      rollouts.push_back(i == nearest ? &rollout_k : &rollout_of(at(nb[i].index), scratch[i]));
    }
    std::vector<Quat> at_phase(nb.size());
    for (Eigen::Index j = 0; j < ts.size(); ++j) {
      for (std::size_t i = 0; i < nb.size(); ++i) {
        at_phase[i] = rollouts[i]->at(ts(j) * at(nb[i].index).dmp.tau / out.tau);
      }
      qs[static_cast<std::size_t>(j)] = lwr::normalized_component_mean(at_phase, cs);
    }
    // The normalized mean ends near, not at, the generalized goal: a constant rotation fading in
    // over the last part moves its end there.
    const Eigen::Vector3d e_end = log_difference(out.goal_o, qs.back());
    for (Eigen::Index j = 0; j < ts.size(); ++j) {
      const auto ju = static_cast<std::size_t>(j);
      blended[ju] = qexp(end_weight(ts(j)) * e_end) * qs[ju];
    }
  }
  make_sign_continuous(qs);

  // Likewise the start: a constant rotation fading out over the first part moves the sampled
  // start onto the generalized one and keeps the shape and the start velocity. (Where the weight
  // is 0 the rotation is the identity, exactly, and skipped.)
  const Eigen::Vector3d e0 = log_difference(out.q0, blended.front());
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const double fade = 1.0 - smoothstep5(ts(j) / window);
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
  const double rest = kRestShareOfBlend * window;
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const double pull = smoothstep5((ts(j) - (out.tau - rest)) / rest);
    if (pull != 0.0) blended[ju] = slerp(blended[ju], out.goal_o, pull);
  }
  blended.front() = out.q0;
  blended.back() = out.goal_o;
  make_sign_continuous(blended);

  // Re-fit a fresh orientation DMP with the generalized tau and goal (Sec. IV-B, [4]) by the fit
  // of cdmp-fit (fit_orientation, on the servo grid of step dt), on the blended trajectory
  // followed by a stretch at rest at the goal. Fitted on [0, tau] only, the forcing term would be
  // pinned to zero at x(tau) alone and left free below it, where the last kernel extrapolates it
  // (f ~ w_N x) and drives the DMP away from its goal after tau; the samples at rest (forcing
  // target exactly 0) fix it there too.
  const Eigen::Index rest_steps =
      static_cast<Eigen::Index>(std::ceil(kRestExtension * static_cast<double>(steps)));
  const double dt = out.tau / static_cast<double>(steps);
  Eigen::VectorXd target_ts(ts.size() + rest_steps);
  target_ts << ts, Eigen::VectorXd::LinSpaced(rest_steps, out.tau + dt,
                                              out.tau + static_cast<double>(rest_steps) * dt);
  out.weights_o = fit_orientation(out, target_ts, blended, dt, options_.fit.ridge);

  if (diagnostics) {
    diagnostics->bandwidth = h;
    diagnostics->neighbours = nb;
    diagnostics->coefficients = cs;
    diagnostics->nearest = nb[nearest].index;
    diagnostics->ts = ts;
    diagnostics->qs = std::move(qs);
    diagnostics->qs_blended = std::move(blended);
  }
  return out;
}

std::vector<LeaveOneOutResult> leave_one_out(const PreparedDatabase& prepared, const Database& db,
                                             const GeneralizeOptions& options) {
  if (static_cast<Eigen::Index>(db.size()) != prepared.size()) {
    throw UsageError("leave_one_out: the database is not the one that was prepared");
  }
  std::vector<LeaveOneOutResult> out;
  for (std::size_t i = 0; i < db.size(); ++i) {
    const Trajectory& demo = db[i];
    LeaveOneOutResult res;
    res.name = demo.name;
    res.query = demo.query;
    // The baseline first: it exists whenever there is another demo.
    Eigen::Index nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < db.size(); ++k) {
      const double d = (db[k].query - demo.query).cwiseQuotient(prepared.index().scale()).norm();
      if (k != i && d < best) {
        best = d;
        nearest = static_cast<Eigen::Index>(k);
      }
    }
    if (nearest >= 0) {
      const Trajectory& other = db[static_cast<std::size_t>(nearest)];
      Trajectory scaled = demo;
      scaled.ts = (demo.ts.array() - demo.ts(0)) * (other.duration() / demo.duration());
      Trajectory from_zero = other;
      from_zero.ts = other.ts.array() - other.ts(0);
      const Comparison cmp = compare_trajectories(scaled, from_zero);
      res.nearest = other.name;
      res.nearest_max_orientation_rad = cmp.orientation.max;
      res.nearest_max_position_m = cmp.position.max;
    }
    try {
      const CartesianDmp dmp =
          prepared.generalize(demo.query, options, demo.name, static_cast<Eigen::Index>(i));
      RunOptions run;
      run.dt = options.servo_dt;
      const Trajectory rolled = rollout(dmp, run);
      // Compare at equal phase: the recording's time stamps scaled to the generalized tau.
      Trajectory scaled = demo;
      scaled.ts = (demo.ts.array() - demo.ts(0)) * (dmp.tau / demo.duration());
      const Comparison cmp = compare_trajectories(scaled, rolled);
      res.ok = true;
      res.max_orientation_rad = cmp.orientation.max;
      res.max_position_m = cmp.position.max;
    } catch (const DataError& e) {
      res.error = e.what();
    } catch (const NumericalError& e) {
      res.error = e.what();
    }
    out.push_back(std::move(res));
  }
  return out;
}

double choose_bandwidth(const PreparedDatabase& prepared, const Database& db,
                        const GeneralizeOptions& options, const std::vector<double>& factors) {
  const double spacing = prepared.index().median_spacing();
  double best_h = 0.0, best_score = 0.0;
  for (const double factor : factors) {
    GeneralizeOptions trial = options;
    trial.bandwidth = factor * spacing;
    const auto results = leave_one_out(prepared, db, trial);
    double sum2 = 0.0;
    bool all = true;
    for (const auto& r : results) {
      all = all && r.ok;
      sum2 += r.max_orientation_rad * r.max_orientation_rad;
    }
    if (!all) continue;
    const double score = std::sqrt(sum2 / static_cast<double>(results.size()));
    if (best_h == 0.0 || score < best_score) {
      best_h = trial.bandwidth;
      best_score = score;
    }
  }
  if (best_h == 0.0) {
    throw DataError("", fmt::format("no candidate bandwidth ({} to {} times the query spacing "
                                    "{:g}) lets every demo be generalized from the others: give "
                                    "--bandwidth or use --local-model constant",
                                    factors.front(), factors.back(), spacing));
  }
  return best_h;
}

}  // namespace cdmp
