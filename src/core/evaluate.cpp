#include "cdmp/evaluate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdmp/compare.hpp"
#include "cdmp/error.hpp"
#include "cdmp/lwr.hpp"
#include "cdmp/rollout.hpp"

namespace cdmp {

namespace {

// The poses of `t` with its time stamps from its start, held at its last pose up to `until` (s
// from its start) when it ends before.
Trajectory poses_from_zero(const Trajectory& t, double until) {
  Trajectory out;
  out.name = t.name;
  const Eigen::Index n = t.size();
  const bool hold = until > t.duration();
  out.ts.resize(n + (hold ? 1 : 0));
  out.ps.resize(out.ts.size(), 3);
  out.ts.head(n) = t.ts.array() - t.ts(0);
  out.ps.topRows(n) = t.ps;
  out.qs = t.qs;
  if (hold) {
    out.ts(n) = until;
    out.ps.row(n) = t.ps.row(n - 1);
    out.qs.push_back(t.qs.back());
  }
  return out;
}

TimedError error_of(const Comparison& cmp) {
  return TimedError{cmp.orientation.rms, cmp.position.rms, cmp.orientation.max, cmp.position.max};
}

// The prediction compared with the demo on the demo's own time stamps from its start.
TimedError timed_error(const Trajectory& demo, const Trajectory& prediction) {
  return error_of(compare_trajectories(poses_from_zero(demo, 0.0),
                                       poses_from_zero(prediction, demo.duration())));
}

// The timed error of `prediction` into `timed` and, with DTW options, its shape-only error
// (CompareOptions::align) into `shaped`.
void errors(const Trajectory& demo, const Trajectory& prediction,
            const std::optional<DtwOptions>& shape, TimedError& timed, TimedError& shaped) {
  timed = timed_error(demo, prediction);
  if (!shape) return;
  CompareOptions aligned;
  aligned.align = shape;
  shaped = error_of(
      compare_trajectories(poses_from_zero(demo, 0.0), poses_from_zero(prediction, 0.0), aligned));
}

// The pose of `t` at time u * duration from its start (u in [0, 1]): linear in position, SLERP in
// orientation between the neighbouring samples.
void pose_at_phase(const Trajectory& t, double u, Eigen::Vector3d& p, Quat& q) {
  const double time = t.ts(0) + u * t.duration();
  const Eigen::Index n = t.size();
  const auto* it = std::upper_bound(t.ts.data(), t.ts.data() + n, time);
  const Eigen::Index hi = std::clamp<Eigen::Index>(it - t.ts.data(), 1, n - 1);
  const Eigen::Index lo = hi - 1;
  const double a = std::clamp((time - t.ts(lo)) / (t.ts(hi) - t.ts(lo)), 0.0, 1.0);
  p = (1.0 - a) * t.ps.row(lo).transpose() + a * t.ps.row(hi).transpose();
  q = slerp(t.qs[static_cast<std::size_t>(lo)], t.qs[static_cast<std::size_t>(hi)], a);
}

// The weighted mean of the durations of the demos `which` (weights cs, summing to 1).
double mean_duration(const Database& db, const std::vector<std::size_t>& which,
                     const Eigen::VectorXd& cs) {
  double duration = 0.0;
  for (std::size_t i = 0; i < which.size(); ++i) {
    duration += cs(static_cast<Eigen::Index>(i)) * db[which[i]].duration();
  }
  return duration;
}

// `t` with its time stamps from its start scaled uniformly to last `duration` s.
Trajectory retimed(const Trajectory& t, double duration) {
  Trajectory out = t;
  out.ts = (t.ts.array() - t.ts(0)) * (duration / t.duration());
  return out;
}

// The weighted mean of the demos `which` (weights cs, summing to 1) at equal phase: the duration
// and positions averaged, the orientations by the Karcher mean on S^3 (lwr::sphere_mean), on
// `samples` phases.
Trajectory mean_of_demos(const Database& db, const std::vector<std::size_t>& which,
                         const Eigen::VectorXd& cs, Eigen::Index samples) {
  Trajectory out;
  out.name = "mean";
  const double duration = mean_duration(db, which, cs);
  std::vector<std::string> names;
  for (const std::size_t k : which) names.push_back(db[k].name);
  out.ts = Eigen::VectorXd::LinSpaced(samples, 0.0, duration);
  out.ps.resize(samples, 3);
  out.qs.resize(static_cast<std::size_t>(samples));
  std::vector<Quat> qs(which.size());
  lwr::MeanOptions mean;
  mean.tolerance = 1e-10;
  for (Eigen::Index j = 0; j < samples; ++j) {
    const double u = static_cast<double>(j) / static_cast<double>(samples - 1);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < which.size(); ++i) {
      Eigen::Vector3d p;
      pose_at_phase(db[which[i]], u, p, qs[i]);
      sum += cs(static_cast<Eigen::Index>(i)) * p;
    }
    out.ps.row(j) = sum.transpose();
    out.qs[static_cast<std::size_t>(j)] = lwr::sphere_mean(qs, cs, mean, "orientation", names);
  }
  make_sign_continuous(out.qs);
  return out;
}

// The baselines of demo i at bandwidth h > 0: the kernel-weighted mean of the others, and its
// duration given to the demo's own recording (the reference of timing alone), timed.
void kernel_baselines(const PreparedDatabase& prepared, const Database& db, std::size_t i, double h,
                      const std::optional<DtwOptions>& shape, LeaveOneOutResult& res) {
  const Trajectory& demo = db[i];
  const auto nb = prepared.index().kernel_weights(demo.query, h, static_cast<Eigen::Index>(i));
  if (nb.empty()) return;
  std::vector<std::size_t> inside;
  Eigen::VectorXd ks(static_cast<Eigen::Index>(nb.size()));
  for (std::size_t k = 0; k < nb.size(); ++k) {
    inside.push_back(static_cast<std::size_t>(nb[k].index));
    ks(static_cast<Eigen::Index>(k)) = nb[k].weight;  // Eq. 17
  }
  const Eigen::VectorXd cs = ks / ks.sum();
  errors(demo, mean_of_demos(db, inside, cs, demo.size()), shape, res.kernel_mean_timed,
         res.kernel_mean_shape);
  errors(demo, retimed(demo, mean_duration(db, inside, cs)), shape, res.own_path_timed,
         res.own_path_shape);
}

// The baselines of demo i: the nearest other demo (Eq. 15, scaled query distance), at equal phase
// and timed; unless h < 0, the plain mean of the others and (for h > 0) kernel_baselines, timed.
void baselines(const PreparedDatabase& prepared, const Database& db, std::size_t i, double h,
               const std::optional<DtwOptions>& shape, LeaveOneOutResult& res) {
  const Trajectory& demo = db[i];
  Eigen::Index nearest = -1;
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> others;
  for (std::size_t k = 0; k < db.size(); ++k) {
    const double d = (db[k].query - demo.query).cwiseQuotient(prepared.index().scale()).norm();
    if (k == i) continue;
    others.push_back(k);
    if (d < best) {
      best = d;
      nearest = static_cast<Eigen::Index>(k);
    }
  }
  if (nearest < 0) return;
  const Trajectory& other = db[static_cast<std::size_t>(nearest)];
  const Trajectory scaled = retimed(demo, other.duration());
  Trajectory from_zero = other;
  from_zero.ts = other.ts.array() - other.ts(0);
  const Comparison cmp = compare_trajectories(scaled, from_zero);
  res.nearest = other.name;
  res.nearest_max_orientation_rad = cmp.orientation.max;
  res.nearest_max_position_m = cmp.position.max;
  if (h < 0.0) return;
  errors(demo, other, shape, res.nearest_timed, res.nearest_shape);
  const Eigen::Index samples = demo.size();
  const auto n = static_cast<Eigen::Index>(others.size());
  errors(demo,
         mean_of_demos(db, others, Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n)),
                       samples),
         shape, res.mean_timed, res.mean_shape);
  if (h > 0.0) kernel_baselines(prepared, db, i, h, shape, res);
}

// Demo i generalized from the others. With alignment (PreparedDatabase::reference() >= 0) the
// preparation depends on every demo (the reference, each demo's warp to it), so the others are
// prepared again without demo i, which then takes no part in its own alignment; without, each
// demo is prepared on its own and demo i is simply excluded.
CartesianDmp generalize_left_out(const PreparedDatabase& prepared, const Database& db,
                                 std::size_t i, const GeneralizeOptions& options) {
  const Trajectory& demo = db[i];
  if (prepared.reference() < 0) {
    return generalize(prepared, demo.query, options, demo.name, static_cast<Eigen::Index>(i));
  }
  Database others;
  for (std::size_t k = 0; k < db.size(); ++k) {
    if (k != i) others.push_back(db[k]);
  }
  const PreparedDatabase without(others, prepared.options(), prepared.where());
  return generalize(without, demo.query, options, demo.name);
}

// Demo i generalized from the others and compared with its recording, at equal phase (the
// recording's time stamps scaled to the generalized tau) and timed.
void generalized_error(const PreparedDatabase& prepared, const Database& db, std::size_t i,
                       const GeneralizeOptions& options, LooStart start, Integrator integrator,
                       const std::optional<DtwOptions>& shape, LeaveOneOutResult& res) {
  const Trajectory& demo = db[i];
  GeneralizeOptions own = options;
  if (start == LooStart::recorded) {
    own.start_position = demo.ps.row(0).transpose();
    own.start_orientation = demo.qs.front();
  }
  try {
    const CartesianDmp dmp = generalize_left_out(prepared, db, i, own);
    RunOptions run;
    run.dt = options.servo_dt;
    run.integrator = integrator;
    const Trajectory rolled = rollout(dmp, run);
    const Comparison cmp = compare_trajectories(retimed(demo, dmp.tau), rolled);
    res.ok = true;
    res.max_orientation_rad = cmp.orientation.max;
    res.max_position_m = cmp.position.max;
    run.end_time = std::max(dmp.tau, demo.duration());
    errors(demo, rollout(dmp, run), shape, res.timed, res.shape);
  } catch (const DataError& e) {
    res.error = e.what();
  } catch (const NumericalError& e) {
    res.error = e.what();
  }
}

}  // namespace

// leave_one_out, with the timed baselines or (for the bandwidth choice) without.
std::vector<LeaveOneOutResult> leave_one_out_of(const PreparedDatabase& prepared,
                                                const Database& db,
                                                const GeneralizeOptions& options, LooStart start,
                                                Integrator integrator, bool timed_baselines,
                                                const std::optional<DtwOptions>& shape) {
  if (static_cast<Eigen::Index>(db.size()) != prepared.size()) {
    throw UsageError("leave_one_out: the database is not the one that was prepared");
  }
  // The bandwidth of the kernel-weighted baseline; without one (fewer than two distinct queries)
  // that baseline is left out and generalize() says why it cannot answer.
  double h = options.bandwidth;
  if (!(h > 0.0) && prepared.median_spacing() > 0.0) h = prepared.default_bandwidth();
  // The database prepared without a demo has its own spacing: the bandwidth stays the whole one's.
  GeneralizeOptions fixed = options;
  if (prepared.reference() >= 0 && h > 0.0) fixed.bandwidth = h;
  std::vector<LeaveOneOutResult> out;
  for (std::size_t i = 0; i < db.size(); ++i) {
    LeaveOneOutResult res;
    res.name = db[i].name;
    res.query = db[i].query;
    baselines(prepared, db, i, timed_baselines ? h : -1.0, shape, res);
    generalized_error(prepared, db, i, fixed, start, integrator, shape, res);
    out.push_back(std::move(res));
  }
  return out;
}

std::vector<LeaveOneOutResult> leave_one_out(const PreparedDatabase& prepared, const Database& db,
                                             const GeneralizeOptions& options, LooStart start,
                                             Integrator integrator,
                                             const std::optional<DtwOptions>& shape) {
  return leave_one_out_of(prepared, db, options, start, integrator, true, shape);
}

double choose_bandwidth(const PreparedDatabase& prepared, const Database& db,
                        const GeneralizeOptions& options, const std::vector<double>& factors,
                        LooStart start) {
  const double spacing = prepared.index().median_spacing();
  double best_h = 0.0, best_score = 0.0;
  for (const double factor : factors) {
    GeneralizeOptions trial = options;
    trial.bandwidth = factor * spacing;
    const auto results = leave_one_out_of(prepared, db, trial, start, Integrator::euler, false, {});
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
