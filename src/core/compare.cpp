#include "cdmp/compare.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/quaternion.hpp"

namespace cdmp {

namespace {

std::string demo_label(const Trajectory& traj) {
  return traj.name.empty() ? std::string("the trajectory")
                           : fmt::format("demo '{}'", detail::printable(traj.name));
}

// b's orientation and position at time t, within b's span (t is clamped to it): SLERP between
// the neighbouring orientations (shorter arc), linear between positions. `k` is the index of
// the interval searched last; time stamps queried in increasing order make this linear overall.
void evaluate_at(const Trajectory& b, double t, Eigen::Index& k, Quat& q, Eigen::Vector3d& p) {
  const Eigen::Index last = b.size() - 1;
  if (t <= b.ts(0)) {
    q = b.qs.front();
    p = b.ps.row(0).transpose();
    return;
  }
  if (t >= b.ts(last)) {
    q = b.qs.back();
    p = b.ps.row(last).transpose();
    return;
  }
  while (k + 1 < last && b.ts(k + 1) < t) ++k;
  const double f = (t - b.ts(k)) / (b.ts(k + 1) - b.ts(k));
  const auto kk = static_cast<std::size_t>(k);
  q = slerp(b.qs[kk], b.qs[kk + 1], f);
  p = ((1.0 - f) * b.ps.row(k) + f * b.ps.row(k + 1)).transpose();
}

// Throws DataError placed at where_y unless y holds every demo name of x.
void check_names(const Database& x, const Database& y, const std::string& where_x,
                 const std::string& where_y) {
  std::vector<std::string> missing;
  for (const Trajectory& demo : x) {
    const bool found = std::any_of(
        y.begin(), y.end(), [&](const Trajectory& other) { return other.name == demo.name; });
    if (!found) missing.push_back(fmt::format("'{}'", detail::printable(demo.name)));
  }
  if (missing.empty()) return;
  throw DataError(where_y,
                  fmt::format("has no demo {} of {} ({} demos there, {} here); both "
                              "must hold the same demo names, or one demo each",
                              fmt::join(missing, ", "), where_x.empty() ? "the other" : where_x,
                              x.size(), y.size()));
}

// The rows of a compared with b (those b covers; throws when b does not cover a unless
// overlap_only, and when none is covered), with the time of b each is compared with: its own.
std::vector<std::pair<Eigen::Index, double>> timed_rows(const Trajectory& a, const Trajectory& b,
                                                        const CompareOptions& options,
                                                        const std::string& where_b) {
  const double tol = options.time_tolerance;
  const double a0 = a.ts(0), a1 = a.ts(a.size() - 1);
  const double b0 = b.ts(0), b1 = b.ts(b.size() - 1);
  const bool covers = b0 <= a0 + tol && b1 >= a1 - tol;
  if (!covers && !options.overlap_only) {
    throw DataError(where_b, fmt::format("{} spans t = [{}, {}] s and does not cover the first "
                                         "trajectory's [{}, {}] s (tolerance {} s); {}",
                                         demo_label(b), b0, b1, a0, a1, tol, options.overlap_hint));
  }
  std::vector<std::pair<Eigen::Index, double>> rows;
  rows.reserve(static_cast<std::size_t>(a.size()));
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (a.ts(i) >= b0 - tol && a.ts(i) <= b1 + tol) rows.emplace_back(i, a.ts(i));
  }
  if (rows.empty()) {
    throw DataError(where_b, fmt::format("{} spans t = [{}, {}] s, which holds no time stamp of "
                                         "the first trajectory's [{}, {}] s: they do not overlap",
                                         demo_label(b), b0, b1, a0, a1));
  }
  return rows;
}

// Every row of a with the time of b it matches by DTW (CompareOptions::align).
std::vector<std::pair<Eigen::Index, double>> aligned_rows(const Trajectory& a, const Trajectory& b,
                                                          const DtwOptions& dtw) {
  const Eigen::VectorXd times = matched_times(a, b, dtw);
  std::vector<std::pair<Eigen::Index, double>> rows;
  for (Eigen::Index i = 0; i < a.size(); ++i) rows.emplace_back(i, times(i));
  return rows;
}

}  // namespace

DistanceStats distance_stats(const Eigen::VectorXd& ts, const Eigen::VectorXd& ds) {
  if (ds.size() == 0 || ts.size() != ds.size()) {
    throw DataError("", fmt::format("distance statistics need equal sizes >= 1, got {} and {}",
                                    ts.size(), ds.size()));
  }
  DistanceStats stats;
  Eigen::Index at = 0;
  stats.max = ds.maxCoeff(&at);
  stats.t_at_max = ts(at);
  const double k = static_cast<double>(ds.size());
  // Scaled sums, so that distances near the largest double do not overflow to inf.
  stats.rms = (ds / std::sqrt(k)).stableNorm();
  stats.mean = (ds / k).sum();
  stats.final = ds(ds.size() - 1);
  return stats;
}

Comparison compare_trajectories(const Trajectory& a, const Trajectory& b,
                                const CompareOptions& options, const std::string& where_b) {
  if (a.size() < 1 || b.size() < 1) {
    throw DataError(a.size() < 1 ? "" : where_b, "an empty trajectory cannot be compared");
  }
  const std::vector<std::pair<Eigen::Index, double>> rows =
      options.align ? aligned_rows(a, b, *options.align) : timed_rows(a, b, options, where_b);
  const bool same_stamps = !options.align && a.size() == b.size() && a.ts == b.ts;
  const auto n = static_cast<Eigen::Index>(rows.size());
  Comparison result;
  result.name = a.name;
  result.interpolated = !same_stamps;
  result.ts.resize(n);
  result.d_rads.resize(n);
  result.d_ms.resize(n);
  Eigen::Index k = 0;
  for (Eigen::Index r = 0; r < n; ++r) {
    const auto [i, t] = rows[static_cast<std::size_t>(r)];
    Quat qb;
    Eigen::Vector3d pb;
    if (same_stamps) {
      qb = b.qs[static_cast<std::size_t>(i)];
      pb = b.ps.row(i).transpose();
    } else {
      evaluate_at(b, t, k, qb, pb);
    }
    result.ts(r) = a.ts(i);
    result.d_rads(r) = distance(a.qs[static_cast<std::size_t>(i)], qb);  // Eq. 9
    result.d_ms(r) = (a.ps.row(i).transpose() - pb).stableNorm();
  }
  result.orientation = distance_stats(result.ts, result.d_rads);
  result.position = distance_stats(result.ts, result.d_ms);
  return result;
}

std::vector<Comparison> compare_databases(const Database& a, const Database& b,
                                          const CompareOptions& options, const std::string& where_a,
                                          const std::string& where_b) {
  if (a.empty()) throw DataError(where_a, "holds no trajectory");
  if (b.empty()) throw DataError(where_b, "holds no trajectory");
  if (a.size() == 1 && b.size() == 1) {
    return {compare_trajectories(a.front(), b.front(), options, where_b)};
  }
  check_names(a, b, where_a, where_b);
  check_names(b, a, where_b, where_a);
  std::map<std::string, const Trajectory*> by_name;
  for (const Trajectory& demo : b) by_name[demo.name] = &demo;
  std::vector<Comparison> results;
  results.reserve(a.size());
  for (const Trajectory& demo : a) {
    results.push_back(compare_trajectories(demo, *by_name.at(demo.name), options, where_b));
  }
  return results;
}

PooledStats pool(const std::vector<Comparison>& comparisons) {
  if (comparisons.empty()) throw DataError("", "there is no comparison to pool");
  PooledStats pooled;
  pooled.orientation.max = -1.0;
  pooled.position.max = -1.0;
  for (const Comparison& c : comparisons) {
    pooled.samples += c.ts.size();
    if (c.orientation.max > pooled.orientation.max) {
      pooled.orientation.max = c.orientation.max;
      pooled.orientation.t_at_max = c.orientation.t_at_max;
      pooled.name_at_max_rad = c.name;
    }
    if (c.position.max > pooled.position.max) {
      pooled.position.max = c.position.max;
      pooled.position.t_at_max = c.position.t_at_max;
      pooled.name_at_max_m = c.name;
    }
    pooled.orientation.final = std::max(pooled.orientation.final, c.orientation.final);
    pooled.position.final = std::max(pooled.position.final, c.position.final);
  }
  // Sums scaled by the largest distance, so that they cannot overflow.
  const double k = static_cast<double>(pooled.samples);
  const double scale_rad = pooled.orientation.max > 0.0 ? pooled.orientation.max : 1.0;
  const double scale_m = pooled.position.max > 0.0 ? pooled.position.max : 1.0;
  double sum_rad = 0.0, sum2_rad = 0.0, sum_m = 0.0, sum2_m = 0.0;
  for (const Comparison& c : comparisons) {
    sum_rad += (c.d_rads / scale_rad).sum();
    sum2_rad += (c.d_rads / scale_rad).squaredNorm();
    sum_m += (c.d_ms / scale_m).sum();
    sum2_m += (c.d_ms / scale_m).squaredNorm();
  }
  pooled.orientation.mean = scale_rad * (sum_rad / k);
  pooled.orientation.rms = scale_rad * std::sqrt(sum2_rad / k);
  pooled.position.mean = scale_m * (sum_m / k);
  pooled.position.rms = scale_m * std::sqrt(sum2_m / k);
  return pooled;
}

}  // namespace cdmp
