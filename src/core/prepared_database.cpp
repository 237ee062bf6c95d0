#include "cdmp/prepared_database.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/rollout.hpp"

namespace cdmp {

namespace {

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

// The reference of the alignment: the demo whose scaled query is nearest the mean of the scaled
// queries (the lowest index among equals). Chosen from the queries alone, before any alignment,
// and central in the space the regression weighs the demos in; M - 1 alignments in all.
Eigen::Index central_demo(const std::vector<Eigen::VectorXd>& queries,
                          const Eigen::VectorXd& scale) {
  const Eigen::Index dims = queries.front().size();
  const Eigen::VectorXd s = scale.size() == dims ? scale : Eigen::VectorXd::Ones(dims);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(dims);
  for (const Eigen::VectorXd& query : queries) mean += query.cwiseQuotient(s);
  mean /= static_cast<double>(queries.size());
  Eigen::Index best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const double d = (queries[i].cwiseQuotient(s) - mean).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<Eigen::Index>(i);
    }
  }
  return best;
}

// A piecewise-linear function through (xs, ys), xs increasing, at x (clamped to [xs(0), xs(n-1)]).
double interpolate(const Eigen::VectorXd& xs, const Eigen::VectorXd& ys, double x) {
  const Eigen::Index n = xs.size();
  if (n == 1 || !(x > xs(0))) return ys(0);
  if (x >= xs(n - 1)) return ys(n - 1);
  const auto* it = std::upper_bound(xs.data(), xs.data() + n, x);
  const Eigen::Index hi = it - xs.data(), lo = hi - 1;
  const double f = (x - xs(lo)) / (xs(hi) - xs(lo));
  return (1.0 - f) * ys(lo) + f * ys(hi);
}

// The warp of Demo::warp from the time map of a demo (times from its start, over its duration
// d) at the reference's stamps ref_ts (from its start, over duration r): sampled at u_k, then
// smoothed by a centred 5-point mean (ends kept at 0 and 1), which keeps it non-decreasing and
// takes out the steps of DTW's sample-wise matching.
Eigen::VectorXd warp_of(const Eigen::VectorXd& ref_ts, const Eigen::VectorXd& map, double r,
                        double d) {
  constexpr Eigen::Index kK = PreparedDatabase::kWarpSamples;
  Eigen::VectorXd w(kK);
  for (Eigen::Index k = 0; k < kK; ++k) {
    const double u = static_cast<double>(k) / static_cast<double>(kK - 1);
    w(k) = std::clamp(interpolate(ref_ts, map, u * r) / d, 0.0, 1.0);
  }
  Eigen::VectorXd smooth = w;
  for (Eigen::Index k = 1; k + 1 < kK; ++k) {
    const Eigen::Index lo = std::max<Eigen::Index>(0, k - 2), hi = std::min(kK - 1, k + 2);
    smooth(k) = w.segment(lo, hi - lo + 1).mean();
  }
  smooth(0) = 0.0;
  smooth(kK - 1) = 1.0;
  return smooth;
}

// The times of `demo` (from its start) that DTW matches to the reference's samples.
Eigen::VectorXd matched_map(const Trajectory& ref, const Trajectory& demo, const DtwOptions& dtw) {
  return matched_times(ref, demo, dtw).array() - demo.ts(0);
}

// `demo` aligned to `ref` by DTW (PrepareOptions::align) from its matched times `map`
// (matched_map): its poses at the times it matches the reference's samples, stamped with the
// reference's normalized times over its own duration; and its warp (Demo::warp).
Trajectory aligned_demo(const Trajectory& ref, const Trajectory& demo, const Eigen::VectorXd& map,
                        Eigen::VectorXd& warp) {
  const Eigen::VectorXd ref_ts = ref.ts.array() - ref.ts(0);
  const double r = ref.duration(), d = demo.duration();
  Trajectory out;
  out.name = demo.name;
  out.query = demo.query;
  out.ts.resize(ref.size());
  out.ps.resize(ref.size(), 3);
  out.qs.resize(static_cast<std::size_t>(ref.size()));
  for (Eigen::Index j = 0; j < ref.size(); ++j) {
    Eigen::Vector3d p;
    pose_at(demo, demo.ts(0) + map(j), out.qs[static_cast<std::size_t>(j)], p);
    out.ps.row(j) = p.transpose();
    out.ts(j) = ref_ts(j) / r * d;
  }
  make_sign_continuous(out.qs);
  warp = warp_of(ref_ts, map, r, d);
  return out;
}

// The error for a source whose demos differ between two of its reads (`count` at first).
DataError changed_between_reads(const std::string& where, std::size_t count) {
  return DataError(where, fmt::format("the demonstrations changed between the two reads of the "
                                      "preparation ({} demos at first)",
                                      count));
}

}  // namespace

Database PreparedDatabase::align_demos(const Database& db) {
  std::vector<Eigen::VectorXd> queries;
  for (const Trajectory& demo : db) queries.push_back(demo.query);
  reference_ = central_demo(queries, options_.query_scale);
  const Trajectory& ref = db[static_cast<std::size_t>(reference_)];
  Database out;
  out.reserve(db.size());
  warps_.resize(db.size());
  for (std::size_t i = 0; i < db.size(); ++i) {
    out.push_back(align(ref, db[i], nullptr, warps_[i]));
  }
  return out;
}

Trajectory PreparedDatabase::align(const Trajectory& ref, const Trajectory& demo,
                                   const Eigen::VectorXd* map, Eigen::VectorXd& warp) const {
  try {
    return aligned_demo(ref, demo, map != nullptr ? *map : matched_map(ref, demo, options_.dtw),
                        warp);
  } catch (const DataError& e) {
    throw DataError(where_, e.what());
  }
}

struct PreparedDatabase::Build {
  std::size_t checked = 0;         // demos checked
  Eigen::Index dims = 0;           // the first demo's query dimension
  std::string first;               // the first demo's name
  double dense_bytes = 0.0;        // the demos' rollouts at dense_dt (max_dense_bytes)
  int n_basis = 2;                 // the largest N the demos need (basis_search)
  std::vector<std::string> names;  // of the first read, when the source is read twice
  std::vector<Eigen::VectorXd> queries;
};

// The streaming preparation with alignment: the demos are read for their checks and queries
// (which give the reference), for the reference, with a basis search for each one's N on its
// aligned copy (keeping its matched times), and for the fits; each read is checked against the
// first (the same names in the same order).
void PreparedDatabase::prepare_aligned(const DemoSource& source) {
  Build build;
  std::vector<Eigen::VectorXd> queries;
  source([&](const Trajectory& demo) {
    check_demo(demo, build);
    build.names.push_back(demo.name);
    queries.push_back(demo.query);
  });
  if (queries.empty()) throw DataError(where_, "the database holds no demonstrations");
  reference_ = central_demo(queries, options_.query_scale);
  // Each later read: demo i must be the first read's demo i.
  const auto read = [&](const auto& visit) {
    std::size_t i = 0;
    source([&](const Trajectory& demo) {
      if (i >= build.names.size() || demo.name != build.names[i])
        throw changed_between_reads(where_, build.names.size());
      visit(i++, demo);
    });
    if (i != build.names.size()) throw changed_between_reads(where_, build.names.size());
  };
  Trajectory ref;
  read([&](std::size_t i, const Trajectory& demo) {
    if (static_cast<Eigen::Index>(i) == reference_) ref = demo;
  });
  std::vector<Eigen::VectorXd> maps;  // each demo's matched times, kept from the basis search
  if (options_.fit.basis_search) {
    maps.reserve(build.names.size());
    read([&](std::size_t, const Trajectory& demo) {
      maps.push_back(matched_map(ref, demo, options_.dtw));
      Eigen::VectorXd warp;
      widen_basis(align(ref, demo, &maps.back(), warp), build);
    });
    fix_basis(build);
  }
  demos_.reserve(build.names.size());
  read([&](std::size_t i, const Trajectory& demo) {
    warps_.emplace_back();
    const Trajectory aligned = align(ref, demo, maps.empty() ? nullptr : &maps[i], warps_.back());
    if (!maps.empty()) Eigen::VectorXd().swap(maps[i]);  // no longer needed
    add_demo(aligned, build);
  });
  finish(build);
}

PreparedDatabase::PreparedDatabase(const Database& db, const PrepareOptions& options,
                                   const std::string& where)
    : options_(options), where_(where) {
  prepare_held(db);
}

PreparedDatabase::PreparedDatabase(const DemoSource& source, const PrepareOptions& options,
                                   const std::string& where)
    : options_(options), where_(where) {
  if (!(options.dense_dt > 0.0)) throw UsageError("the dense time step must be > 0");
  if (options.align == TimeAlignment::dtw) {
    prepare_aligned(source);
    return;
  }
  const std::string empty = "the database holds no demonstrations";
  Build first;
  if (options_.fit.basis_search) {
    source([&](const Trajectory& demo) {
      check_demo(demo, first);
      widen_basis(demo, first);
      first.names.push_back(demo.name);
    });
    if (first.names.empty()) throw DataError(where, empty);
    fix_basis(first);
    demos_.reserve(first.names.size());
  }
  // The second read is checked against the first: the N chosen is for these demos.
  const bool again = !first.names.empty();
  const auto changed = [&] { return changed_between_reads(where, first.names.size()); };
  Build build;
  source([&](const Trajectory& demo) {
    if (again && (demos_.size() >= first.names.size() || demo.name != first.names[demos_.size()])) {
      throw changed();
    }
    check_demo(demo, build);
    add_demo(demo, build);
  });
  if (demos_.empty()) throw DataError(where, empty);
  if (again && demos_.size() != first.names.size()) throw changed();
  finish(build);
}

void PreparedDatabase::prepare_held(const Database& db) {
  if (db.empty()) throw DataError(where_, "the database holds no demonstrations");
  if (!(options_.dense_dt > 0.0)) throw UsageError("the dense time step must be > 0");
  Build build;
  for (const Trajectory& demo : db) check_demo(demo, build);
  // With alignment, the demos at aligned phase take the recorded ones' place from here on.
  Database aligned;
  if (options_.align == TimeAlignment::dtw) aligned = align_demos(db);
  const Database& demos = options_.align == TimeAlignment::dtw ? aligned : db;
  if (options_.fit.basis_search) {
    for (const Trajectory& demo : demos) widen_basis(demo, build);
    fix_basis(build);
  }
  demos_.reserve(db.size());
  for (const Trajectory& demo : demos) add_demo(demo, build);
  finish(build);
}

void PreparedDatabase::check_demo(const Trajectory& demo, Build& build) const {
  if (build.checked++ == 0) {
    build.dims = demo.query.size();
    build.first = demo.name;
  }
  // A CSV file without a demo column holds one unnamed demo: say so instead of "demo  has".
  if (demo.query.size() == 0) {
    throw DataError(where_,
                    fmt::format("{} has no query: give every demo a query "
                                "(an HDF5 query attribute, query columns or --query-table)",
                                demo.name.empty() ? std::string("the unnamed demo")
                                                  : "demo " + detail::printable(demo.name)));
  }
  if (demo.query.size() != build.dims) {
    throw DataError(where_, fmt::format("demo {} has a {}-D query but demo {} a {}-D one: all "
                                        "queries must have the same dimension",
                                        detail::printable(demo.name), demo.query.size(),
                                        detail::printable(build.first), build.dims));
  }
  build.dense_bytes += (demo.duration() / options_.dense_dt + 2.0) *
                       (sizeof(Quat) + sizeof(Eigen::Vector3d) + sizeof(double));
}

void PreparedDatabase::widen_basis(const Trajectory& demo, Build& build) const {
  try {
    build.n_basis = std::max(build.n_basis, choose_basis(demo, options_.fit));
  } catch (const DataError& e) {
    throw DataError(where_, e.what());
  }
}

// Eq. 22 pools the demos' weights: with a basis search, one N for all, the largest any of them
// needs (issue 14); options() then holds that N.
void PreparedDatabase::fix_basis(const Build& build) {
  options_.fit.n_basis = build.n_basis;
  options_.fit.basis_search.reset();
}

void PreparedDatabase::add_demo(const Trajectory& raw, Build& build) {
  build.queries.push_back(raw.query);
  Demo d;
  if (!warps_.empty()) d.warp = std::move(warps_[demos_.size()]);
  // Smoothing and derivative estimation once: the prepared demo records every derivative, so
  // fitting it with them kept gives the DMP that fit(raw) would give. A demo that cannot be
  // fitted is named with the database it is in.
  Trajectory prepared;
  try {
    prepared = prepare_demo(raw, options_.fit);
    FitOptions again = options_.fit;
    again.smoothing.enabled = false;
    again.use_recorded_derivatives = true;
    d.dmp = fit(prepared, again);
  } catch (const DataError& e) {
    throw DataError(where_, e.what());
  }
  const DmpConstants& constants = options_.fit.constants;
  d.xs = sample_phases(prepared.ts, d.dmp.tau, constants.alpha_x);  // Eq. 20
  d.sample_w = options_.weighting == SampleWeighting::duration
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
  check.dt = options_.dense_dt;
  check.end_time = std::min(options_.dense_dt, d.dmp.tau);
  rollout(d.dmp, check);
  demos_.push_back(std::move(d));
}

void PreparedDatabase::finish(const Build& build) {
  keeps_rollouts_ = build.dense_bytes <= static_cast<double>(options_.max_dense_bytes);
  if (keeps_rollouts_) {
    for (Demo& d : demos_) integrate(d.dmp, options_.dense_dt, d.rollout);
  }
  warps_.clear();
  queries_.resize(build.dims, static_cast<Eigen::Index>(build.queries.size()));
  for (std::size_t i = 0; i < build.queries.size(); ++i) {
    queries_.col(static_cast<Eigen::Index>(i)) = build.queries[i];
  }
  index_ = lwr::QueryIndex(queries_, options_.query_scale);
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

const PreparedDatabase::Rollout& PreparedDatabase::rollout_of(Eigen::Index i,
                                                              Rollout& scratch) const {
  const Demo& d = demo(i);
  if (keeps_rollouts_) return d.rollout;
  integrate(d.dmp, options_.dense_dt, scratch);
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

}  // namespace cdmp
