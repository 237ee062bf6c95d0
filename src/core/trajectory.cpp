#include "cdmp/trajectory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "cdmp/detail/printable.hpp"
#include "cdmp/detail/trajectory_validation.hpp"
#include "cdmp/error.hpp"

namespace cdmp {

namespace {

// Quaternions closer to unit norm than this are left bit for bit: renormalizing them would only
// move them by rounding, so a file that was read, validated and written again would not read
// back bit-identically. 4 ulp of 1 covers the rounding of |q| itself.
constexpr double kUnitAsIs = 4.0 * std::numeric_limits<double>::epsilon();

// "1e-06" -> "1e-6": tolerances as a person writes them.
std::string format_short(double value) {
  std::string text = fmt::format("{:g}", value);
  const auto e = text.find('e');
  if (e != std::string::npos) {
    std::size_t digits = e + 1;
    if (digits < text.size() && (text[digits] == '-' || text[digits] == '+')) ++digits;
    while (digits + 1 < text.size() && text[digits] == '0') text.erase(digits, 1);
    if (text[e + 1] == '+') text.erase(e + 1, 1);
  }
  return text;
}

// A norm with enough digits that its distance from 1 shows: 0.62, 1.0000015.
std::string format_norm(double norm) {
  const double off = std::abs(norm - 1.0);
  const int digits = off > 0.0 && std::isfinite(off)
                         ? std::max(3, static_cast<int>(std::ceil(-std::log10(off))) + 2)
                         : 3;
  return fmt::format("{:.{}g}", norm, std::min(digits, 17));
}

// What a recording in seconds looks like (issue 13): at most an hour long, and sampled at
// least every 10 s and at most every 10 us.
constexpr double kMaxDuration = 3600.0;
constexpr double kMinMedianStep = 1e-5;
constexpr double kMaxMedianStep = 10.0;

double median_step(const Eigen::VectorXd& ts) {
  std::vector<double> steps(static_cast<std::size_t>(ts.size() - 1));
  for (std::size_t j = 0; j < steps.size(); ++j) {
    steps[j] = ts(static_cast<Eigen::Index>(j) + 1) - ts(static_cast<Eigen::Index>(j));
  }
  const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), middle, steps.end());
  return *middle;
}

bool looks_like_seconds(double duration, double step) {
  return duration <= kMaxDuration && step >= kMinMedianStep && step <= kMaxMedianStep;
}

// Time stamps (at least two, increasing) whose duration or median step is not that of a
// recording in seconds are an error suggesting the unit under which they would be one.
void check_time_unit(const Eigen::VectorXd& ts, const std::string& where) {
  const double duration = ts(ts.size() - 1) - ts(0);
  const double step = median_step(ts);
  if (looks_like_seconds(duration, step)) return;
  const std::pair<const char*, double> units[] = {{"ms", 1e3}, {"us", 1e6}, {"ns", 1e9}};
  std::string hint;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [unit, per_second] : units) {
    // Of the units that fit, the one whose step is nearest a typical 10 ms, in orders of
    // magnitude.
    const double distance = std::abs(std::log10(step / per_second / 1e-2));
    if (looks_like_seconds(duration / per_second, step / per_second) && distance < best) {
      best = distance;
      hint = fmt::format("--time-unit {}", unit);
    }
  }
  if (hint.empty()) hint = "--time-unit ms|us|ns";
  const std::string what =
      duration > kMaxDuration
          ? fmt::format("the time stamps span {:g} s, more than an hour", duration)
          : fmt::format("the median time step is {:g} s, {}", step,
                        step < kMinMedianStep ? "under 10 us" : "over 10 s");
  throw DataError(where, fmt::format("{}; if they are not seconds, give their unit: {} "
                                     "(--time-unit s takes them as seconds; --rate HZ is for "
                                     "files without time stamps)",
                                     what, hint));
}

// Time stamps divided by a given unit whose median step is still under 10 us were not in that
// unit: an error, not a movement a million times too fast.
void check_given_unit(const Eigen::VectorXd& ts, const std::string& unit,
                      const std::string& where) {
  const double step = median_step(ts);
  if (step >= kMinMedianStep) return;
  throw DataError(where, fmt::format("with --time-unit {} the median time step is {:g} s, under "
                                     "10 us: these time stamps are not in {} (seconds already?)",
                                     unit, step, unit));
}

void check_rows(Eigen::Index rows, Eigen::Index t, detail::Member member, std::size_t demo,
                const detail::Locate& locate) {
  if (rows != t) {
    throw DataError(locate(demo, member, -1), fmt::format("{} has {} samples, time has {}",
                                                          detail::member_label(member), rows, t));
  }
}

template <typename Derived>
void check_finite(const Eigen::DenseBase<Derived>& values, detail::Member member, std::size_t demo,
                  const detail::Locate& locate) {
  for (Eigen::Index j = 0; j < values.rows(); ++j) {
    for (Eigen::Index k = 0; k < values.cols(); ++k) {
      if (!std::isfinite(values(j, k))) {
        throw DataError(
            locate(demo, member, j),
            fmt::format("{} is not finite ({})", detail::member_label(member), values(j, k)));
      }
    }
  }
}

}  // namespace

namespace detail {

const char* member_label(Member member) {
  switch (member) {
    case Member::ts:
      return "time";
    case Member::ps:
      return "position";
    case Member::qs:
      return "orientation";
    case Member::vs:
      return "velocity";
    case Member::as:
      return "acceleration";
    case Member::omegas_world:
      return "angular velocity";
    case Member::domegas_world:
      return "angular acceleration";
    case Member::query:
      return "query";
  }
  return "?";
}

void validate(Trajectory& traj, std::size_t demo, const ValidationOptions& options,
              const Locate& locate) {
  const Eigen::Index t = traj.size();
  check_rows(traj.ps.rows(), t, Member::ps, demo, locate);
  check_rows(static_cast<Eigen::Index>(traj.qs.size()), t, Member::qs, demo, locate);
  const std::pair<const std::optional<MatrixX3>*, Member> derivatives[] = {
      {&traj.vs, Member::vs},
      {&traj.as, Member::as},
      {&traj.omegas_world, Member::omegas_world},
      {&traj.domegas_world, Member::domegas_world}};
  for (const auto& [values, member] : derivatives) {
    if (*values) check_rows((*values)->rows(), t, member, demo, locate);
  }
  if (t < options.min_samples) {
    throw DataError(
        locate(demo, Member::ts, -1),
        fmt::format("{} sample{}, at least {} needed", t, t == 1 ? "" : "s", options.min_samples));
  }

  check_finite(traj.query, Member::query, demo, locate);
  check_finite(traj.ts, Member::ts, demo, locate);
  for (Eigen::Index j = 1; j < t; ++j) {
    if (!(traj.ts(j) > traj.ts(j - 1))) {
      throw DataError(locate(demo, Member::ts, j),
                      fmt::format("time {} does not increase (previous sample {})", traj.ts(j),
                                  traj.ts(j - 1)));
    }
  }
  if (options.check_time_unit) {
    check_time_unit(traj.ts, locate(demo, Member::ts, -1));
  } else if (!options.time_unit_given.empty()) {
    check_given_unit(traj.ts, options.time_unit_given, locate(demo, Member::ts, -1));
  }
  check_finite(traj.ps, Member::ps, demo, locate);
  for (const auto& [values, member] : derivatives) {
    if (*values) check_finite(**values, member, demo, locate);
  }

  for (Eigen::Index j = 0; j < t; ++j) {
    Quat& q = traj.qs[static_cast<std::size_t>(j)];
    check_finite(to_wxyz(q).transpose(), Member::qs, demo,
                 [&](std::size_t d, Member m, Eigen::Index) { return locate(d, m, j); });
    const double norm = q.norm();
    if (norm == 0.0) throw DataError(locate(demo, Member::qs, j), "quaternion is zero");
    const double off = std::abs(norm - 1.0);
    if (!(off <= options.norm_tolerance)) {
      // stableNorm: components near 1e155 and beyond square to inf, but their norm is finite.
      throw DataError(
          locate(demo, Member::qs, j),
          fmt::format("quaternion norm {} is not 1 (tolerance {}; a larger "
                      "--norm-tolerance normalizes it)",
                      format_norm(q.coeffs().stableNorm()), format_short(options.norm_tolerance)));
    }
    if (off > kUnitAsIs) {
      q.coeffs() /= norm;
      if (options.normalized != nullptr) {
        ++options.normalized->count;
        options.normalized->largest = std::max(options.normalized->largest, off);
      }
    }
  }
}

void DatabaseCheck::add(Trajectory& traj, std::size_t demo) {
  const auto [it, inserted] = seen_.emplace(traj.name, demo);
  if (!inserted) {
    throw DataError(locate_(demo, Member::ts, -1),
                    fmt::format("demo name '{}' is used twice", printable(traj.name)));
  }
  validate(traj, demo, options_, locate_);
  if (traj.query.size() == 0) return;
  if (query_size_ < 0) {
    query_demo_ = traj.name;
    query_size_ = traj.query.size();
  } else if (traj.query.size() != query_size_) {
    throw DataError(locate_(demo, Member::query, -1),
                    fmt::format("query has dimension {}, demo '{}' has {}", traj.query.size(),
                                printable(query_demo_), query_size_));
  }
}

void validate(Database& db, const ValidationOptions& options, const Locate& locate) {
  DatabaseCheck check(options, locate);
  for (std::size_t i = 0; i < db.size(); ++i) check.add(db[i], i);
}

}  // namespace detail

void validate(Trajectory& traj, const ValidationOptions& options, const std::string& where) {
  detail::validate(traj, 0, options, [&](std::size_t, detail::Member, Eigen::Index row) {
    return row < 0 ? where : fmt::format("{}, sample {}", where, row);
  });
}

void validate(Database& db, const ValidationOptions& options, const std::string& where) {
  detail::validate(db, options, [&](std::size_t demo, detail::Member, Eigen::Index row) {
    const std::string name = detail::printable(db[demo].name);
    if (row < 0) return fmt::format("{}: demo '{}'", where, name);
    return fmt::format("{}: demo '{}', sample {}", where, name, row);
  });
}

}  // namespace cdmp
