#include "cdmp/alignment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "cdmp/error.hpp"

namespace cdmp {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// One point of a step: the offset (di, dj) from the cell (i, j) reached and the weight of its
// local distance.
struct Point {
  int di, dj, weight;
};

// One path of a step pattern: from the cell (i + from_i, j + from_j), whose cost is known,
// through `points` (the last one (0, 0)) to (i, j).
struct Step {
  int from_i, from_j;
  std::array<Point, 3> points;
  int count;
};

// Sakoe and Chiba 1978, Table I, the symmetric forms: a diagonal step weighs 2, a step along one
// axis 1, so that every path from (0, 0) to (n - 1, m - 1) weighs n + m in all.
struct Pattern {
  std::array<Step, 3> steps;
};

constexpr Pattern kSymmetricP0{{{
    {-1, 0, {{{0, 0, 1}}}, 1},
    {-1, -1, {{{0, 0, 2}}}, 1},
    {0, -1, {{{0, 0, 1}}}, 1},
}}};
constexpr Pattern kSymmetricP1{{{
    {-1, -2, {{{0, -1, 2}, {0, 0, 1}}}, 2},
    {-1, -1, {{{0, 0, 2}}}, 1},
    {-2, -1, {{{-1, 0, 2}, {0, 0, 1}}}, 2},
}}};
constexpr Pattern kSymmetricP2{{{
    {-2, -3, {{{-1, -2, 2}, {0, -1, 2}, {0, 0, 1}}}, 3},
    {-1, -1, {{{0, 0, 2}}}, 1},
    {-3, -2, {{{-2, -1, 2}, {-1, 0, 2}, {0, 0, 1}}}, 3},
}}};

const Pattern& pattern_of(int slope) {
  switch (slope) {
    case 0:
      return kSymmetricP0;
    case 1:
      return kSymmetricP1;
    case 2:
      return kSymmetricP2;
    default:
      throw UsageError(fmt::format("the DTW slope constraint must be 0, 1 or 2, got {}", slope));
  }
}

void check_inputs(const Trajectory& a, const Trajectory& b, const DtwOptions& options) {
  check_dtw_options(options);
  for (const Trajectory* t : {&a, &b}) {
    if (t->size() < 1 || t->ps.rows() != t->size() ||
        static_cast<Eigen::Index>(t->qs.size()) != t->size()) {
      throw UsageError(
          fmt::format("DTW needs trajectories with samples and poses for each; "
                      "\"{}\" has {} time stamps, {} positions, {} orientations",
                      t->name, t->size(), t->ps.rows(), t->qs.size()));
    }
  }
}

// The accumulated costs g (n x m, row-major by i) of the recursion and the step taken into each
// cell (-1 where none reached it).
struct Table {
  Eigen::Index n, m;
  std::vector<double> g;
  std::vector<std::int8_t> step;
  double& at(Eigen::Index i, Eigen::Index j) { return g[static_cast<std::size_t>(i * m + j)]; }
};

// The local distances d (n x m) within the window, infinite outside it.
std::vector<double> local_distances(const Trajectory& a, const Trajectory& b,
                                    const DtwOptions& options) {
  const Eigen::Index n = a.size(), m = b.size();
  const double r = options.window * static_cast<double>(std::max(n, m));
  const double slope = n > 1 ? static_cast<double>(m - 1) / static_cast<double>(n - 1) : 0.0;
  std::vector<double> d(static_cast<std::size_t>(n * m), kInfinity);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d pa = a.ps.row(i).transpose();
    for (Eigen::Index j = 0; j < m; ++j) {
      if (std::abs(static_cast<double>(j) - static_cast<double>(i) * slope) > r) continue;
      d[static_cast<std::size_t>(i * m + j)] =
          pose_distance(a.qs[static_cast<std::size_t>(i)], pa, b.qs[static_cast<std::size_t>(j)],
                        b.ps.row(j).transpose(), options.length_scale);
    }
  }
  return d;
}

Table accumulate(const std::vector<double>& d, Eigen::Index n, Eigen::Index m,
                 const Pattern& pattern) {
  Table t{n, m, std::vector<double>(d.size(), kInfinity), std::vector<std::int8_t>(d.size(), -1)};
  const auto local = [&](Eigen::Index i, Eigen::Index j) {
    return d[static_cast<std::size_t>(i * m + j)];
  };
  t.at(0, 0) = 2.0 * local(0, 0);  // the first point counts as a diagonal step
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      if ((i == 0 && j == 0) || !std::isfinite(local(i, j))) continue;
      for (std::size_t s = 0; s < pattern.steps.size(); ++s) {
        const Step& step = pattern.steps[s];
        const Eigen::Index fi = i + step.from_i, fj = j + step.from_j;
        if (fi < 0 || fj < 0) continue;
        double cost = t.at(fi, fj);
        for (int k = 0; k < step.count && std::isfinite(cost); ++k) {
          const Point& p = step.points[static_cast<std::size_t>(k)];
          cost += p.weight * local(i + p.di, j + p.dj);
        }
        if (cost < t.at(i, j)) {
          t.at(i, j) = cost;
          t.step[static_cast<std::size_t>(i * m + j)] = static_cast<std::int8_t>(s);
        }
      }
    }
  }
  return t;
}

// The path into (n - 1, m - 1) back to (0, 0), in forward order.
std::vector<std::pair<Eigen::Index, Eigen::Index>> backtrack(const Table& t,
                                                             const Pattern& pattern) {
  std::vector<std::pair<Eigen::Index, Eigen::Index>> path;
  Eigen::Index i = t.n - 1, j = t.m - 1;
  path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    const Step& step =
        pattern.steps[static_cast<std::size_t>(t.step[static_cast<std::size_t>(i * t.m + j)])];
    // The step's points before (i, j), last to first, then its start.
    for (int k = step.count - 2; k >= 0; --k) {
      const Point& p = step.points[static_cast<std::size_t>(k)];
      path.emplace_back(i + p.di, j + p.dj);
    }
    i += step.from_i;
    j += step.from_j;
    path.emplace_back(i, j);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

Eigen::VectorXd time_map_of(const std::vector<std::pair<Eigen::Index, Eigen::Index>>& path,
                            const Trajectory& b, Eigen::Index n) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(n);
  for (const auto& [i, j] : path) {
    sum(i) += b.ts(j);
    count(i) += 1.0;
  }
  Eigen::VectorXd map = sum.cwiseQuotient(count);
  map(0) = b.ts(0);
  map(n - 1) = b.ts(b.size() - 1);
  return map;
}

}  // namespace

void check_dtw_options(const DtwOptions& options) {
  if (!(options.length_scale > 0.0) || !std::isfinite(options.length_scale)) {
    throw UsageError(fmt::format("the DTW length scale must be a finite number > 0 (m), got {}",
                                 options.length_scale));
  }
  if (!(options.window > 0.0 && options.window <= 1.0)) {
    throw UsageError(fmt::format("the DTW window must be in (0, 1], got {}", options.window));
  }
  pattern_of(options.slope);
}

double pose_distance(const Quat& qa, const Eigen::Vector3d& pa, const Quat& qb,
                     const Eigen::Vector3d& pb, double length_scale) {
  return distance(qa, qb) + (pa - pb).norm() / length_scale;  // Eq. 9 + position
}

void pose_at(const Trajectory& t, double time, Quat& q, Eigen::Vector3d& p) {
  const Eigen::Index n = t.size();
  if (n == 1) {
    q = t.qs.front();
    p = t.ps.row(0).transpose();
    return;
  }
  const auto* it = std::upper_bound(t.ts.data(), t.ts.data() + n, time);
  const Eigen::Index hi = std::clamp<Eigen::Index>(it - t.ts.data(), 1, n - 1);
  const Eigen::Index lo = hi - 1;
  const double f = std::clamp((time - t.ts(lo)) / (t.ts(hi) - t.ts(lo)), 0.0, 1.0);
  q = slerp(t.qs[static_cast<std::size_t>(lo)], t.qs[static_cast<std::size_t>(hi)], f);
  p = ((1.0 - f) * t.ps.row(lo) + f * t.ps.row(hi)).transpose();
}

Trajectory every_kth_sample(const Trajectory& t, Eigen::Index k) {
  if (k < 1) throw UsageError(fmt::format("every_kth_sample: k must be >= 1, got {}", k));
  const Eigen::Index n = t.size();
  const Eigen::Index m = n == 0 ? 0 : (n - 1) / k + 1 + ((n - 1) % k != 0 ? 1 : 0);
  Trajectory out;
  out.name = t.name;
  out.query = t.query;
  out.ts.resize(m);
  out.ps.resize(m, 3);
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Index from = std::min(j * k, n - 1);
    out.ts(j) = t.ts(from);
    out.ps.row(j) = t.ps.row(from);
    out.qs.push_back(t.qs[static_cast<std::size_t>(from)]);
  }
  return out;
}

Eigen::VectorXd matched_times(const Trajectory& a, const Trajectory& b, const DtwOptions& options,
                              Eigen::Index max_samples) {
  check_inputs(a, b, options);
  const Eigen::Index count = std::max<Eigen::Index>(2, std::min({a.size(), b.size(), max_samples}));
  const auto every = [count](const Trajectory& t) {
    return every_kth_sample(t, std::max<Eigen::Index>(1, (t.size() + count - 3) / (count - 1)));
  };
  const Trajectory ca = every(a);
  const Alignment al = dtw_align(ca, every(b), options);
  Eigen::VectorXd out(a.size());
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double t = a.ts(i);
    while (k + 2 < ca.size() && ca.ts(k + 1) <= t) ++k;
    const Eigen::Index hi = std::min<Eigen::Index>(k + 1, ca.size() - 1);
    const double f = hi == k ? 0.0 : std::clamp((t - ca.ts(k)) / (ca.ts(hi) - ca.ts(k)), 0.0, 1.0);
    out(i) = (1.0 - f) * al.time_map(k) + f * al.time_map(hi);
  }
  return out;
}

Alignment dtw_align(const Trajectory& a, const Trajectory& b, const DtwOptions& options) {
  const Pattern& pattern = pattern_of(options.slope);
  check_inputs(a, b, options);
  const Eigen::Index n = a.size(), m = b.size();
  const Table table = accumulate(local_distances(a, b, options), n, m, pattern);
  const double total = table.g.back();
  if (!std::isfinite(total)) {
    throw DataError(b.name, fmt::format("no time warping matches its {} samples to the {} of "
                                        "\"{}\" under the slope constraint {} and window {}: "
                                        "use a smaller slope constraint or a wider window",
                                        m, n, a.name, options.slope, options.window));
  }
  Alignment out;
  out.path = backtrack(table, pattern);
  out.distance = total / static_cast<double>(n + m);
  out.time_map = time_map_of(out.path, b, n);
  return out;
}

}  // namespace cdmp
