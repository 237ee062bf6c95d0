// Dynamic time warping (cdmp/alignment.hpp) on warps known in advance: the identity, a smooth
// warp, a pause, and what the slope constraint and window allow.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "cdmp/alignment.hpp"
#include "cdmp/compare.hpp"
#include "cdmp/error.hpp"
#include "dmp_test_support.hpp"

using cdmp::Alignment;
using cdmp::DtwOptions;
using cdmp::Trajectory;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The analytic movement (cdmp::test) at the times w(t_j) of a uniform grid t_j over [0, 2]
// (`count` samples), stamped with the t_j: the movement played at the rate of the warp w.
template <typename Warp>
Trajectory warped(Eigen::Index count, Warp w) {
  const Eigen::VectorXd grid = Eigen::VectorXd::LinSpaced(count, 0.0, 2.0);
  Trajectory out = cdmp::test::analytic_movement(grid.unaryExpr(w));
  out.ts = grid;
  out.vs.reset();
  out.as.reset();
  out.omegas_world.reset();
  out.domegas_world.reset();
  return out;
}

Trajectory plain(Eigen::Index count) {
  return warped(count, [](double t) { return t; });
}

// Largest number of consecutive steps of the path along one axis only.
int longest_axis_run(const Alignment& a) {
  int run = 0, longest = 0;
  for (std::size_t k = 1; k < a.path.size(); ++k) {
    const bool diagonal =
        a.path[k].first != a.path[k - 1].first && a.path[k].second != a.path[k - 1].second;
    run = diagonal ? 0 : run + 1;
    longest = std::max(longest, run);
  }
  return longest;
}

void check_path_shape(const Alignment& a, Eigen::Index n, Eigen::Index m) {
  REQUIRE_FALSE(a.path.empty());
  CHECK(a.path.front() == std::pair<Eigen::Index, Eigen::Index>(0, 0));
  CHECK(a.path.back() == std::pair<Eigen::Index, Eigen::Index>(n - 1, m - 1));
  for (std::size_t k = 1; k < a.path.size(); ++k) {
    const Eigen::Index di = a.path[k].first - a.path[k - 1].first;
    const Eigen::Index dj = a.path[k].second - a.path[k - 1].second;
    CHECK((di == 0 || di == 1));
    CHECK((dj == 0 || dj == 1));
    CHECK(di + dj >= 1);
  }
  REQUIRE(a.time_map.size() == n);
  for (Eigen::Index i = 1; i < n; ++i) CHECK(a.time_map(i) >= a.time_map(i - 1));
}

}  // namespace

TEST_CASE("pose_distance: Eq. 9 plus the position over the length scale", "[alignment]") {
  const cdmp::Quat qa = cdmp::quat_identity();
  const cdmp::Quat qb = cdmp::from_rotation_vector(Eigen::Vector3d(0.0, 0.3, 0.0));
  CHECK(cdmp::pose_distance(qa, Eigen::Vector3d::Zero(), qb, Eigen::Vector3d(0.03, 0.0, 0.04),
                            0.1) == Approx(0.3 + 0.5).epsilon(1e-14));
  cdmp::Quat minus_qb = qb;
  minus_qb.coeffs() = -qb.coeffs();  // the same orientation
  CHECK(cdmp::pose_distance(qa, Eigen::Vector3d::Zero(), minus_qb, Eigen::Vector3d::Zero(), 1.0) ==
        Approx(0.3).epsilon(1e-14));
}

TEST_CASE("DTW of a trajectory with itself is the diagonal at distance 0", "[alignment]") {
  const Trajectory a = plain(201);
  for (const int slope : {0, 1, 2}) {
    DtwOptions options;
    options.slope = slope;
    const Alignment al = cdmp::dtw_align(a, a, options);
    check_path_shape(al, 201, 201);
    CHECK(al.path.size() == 201);
    CHECK(al.distance == 0.0);
    CHECK(al.time_map == a.ts);
  }
}

TEST_CASE("DTW recovers a known smooth warp within a sample", "[alignment]") {
  // b plays the movement at w(t) = t + 0.15 sin(pi t) (w' in [0.53, 1.47], inside P = 1's
  // slopes [1/2, 2]); a sample t_i of a matches the time w^-1(t_i) of b.
  const auto w = [](double t) { return t + 0.15 * std::sin(kPi * t); };
  const Trajectory a = plain(401);
  const Trajectory b = warped(401, w);
  const double step = 2.0 / 400.0;
  for (const int slope : {0, 1}) {
    DtwOptions options;
    options.slope = slope;
    const Alignment al = cdmp::dtw_align(a, b, options);
    check_path_shape(al, 401, 401);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      // w^-1(t_i) by bisection on [0, 2] (w is increasing).
      double lo = 0.0, hi = 2.0;
      for (int k = 0; k < 60; ++k) (w(0.5 * (lo + hi)) < a.ts(i) ? lo : hi) = 0.5 * (lo + hi);
      worst = std::max(worst, std::abs(al.time_map(i) - 0.5 * (lo + hi)));
    }
    INFO("slope " << slope << ": largest time-map error " << worst << " s");
    CHECK(worst <= step);
    // Far closer than matching the samples at equal time (the diagonal, which DTW weighs 2 per
    // pair over n + m = 2 n).
    double diagonal = 0.0;
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      diagonal += cdmp::pose_distance(a.qs[static_cast<std::size_t>(i)], a.ps.row(i).transpose(),
                                      b.qs[static_cast<std::size_t>(i)], b.ps.row(i).transpose(),
                                      options.length_scale);
    }
    diagonal /= static_cast<double>(a.size());
    INFO("distance " << al.distance << ", at equal time " << diagonal);
    CHECK(al.distance < 0.1 * diagonal);
  }
}

TEST_CASE("the slope constraint limits runs along one axis; P = 0 follows a pause", "[alignment]") {
  // b holds still for 0.2 s at t = 1 (40 samples of 5 ms) and then catches up.
  const auto w = [](double t) {
    return t < 1.0 ? t : t < 1.2 ? 1.0 : 1.0 + (t - 1.2) * (1.0 / 0.8);
  };
  const Trajectory a = plain(401);
  const Trajectory b = warped(401, w);
  DtwOptions options;
  options.slope = 0;
  const Alignment free = cdmp::dtw_align(a, b, options);
  check_path_shape(free, 401, 401);
  CHECK(longest_axis_run(free) >= 30);  // b's pause: many samples of b on one of a
  for (const int slope : {1, 2}) {
    options.slope = slope;
    const Alignment constrained = cdmp::dtw_align(a, b, options);
    check_path_shape(constrained, 401, 401);
    CHECK(longest_axis_run(constrained) <= 1);
    // P = 1: after each step along one axis a diagonal one, P = 2: two.
    for (std::size_t k = 1; k + 1 < constrained.path.size(); ++k) {
      const auto& [i0, j0] = constrained.path[k - 1];
      const auto& [i1, j1] = constrained.path[k];
      if (i1 != i0 && j1 != j0) continue;
      int diagonals = 0;
      for (std::size_t l = k + 1; l < constrained.path.size() && diagonals < slope; ++l) {
        const bool diagonal = constrained.path[l].first != constrained.path[l - 1].first &&
                              constrained.path[l].second != constrained.path[l - 1].second;
        if (!diagonal) break;
        ++diagonals;
      }
      const bool at_end = k + static_cast<std::size_t>(diagonals) + 1 == constrained.path.size();
      CHECK((diagonals == slope || at_end));
    }
    CHECK(constrained.distance > free.distance);  // the pause cannot be followed exactly
  }
}

TEST_CASE("the window keeps the path near the diagonal", "[alignment]") {
  const auto w = [](double t) { return t + 0.15 * std::sin(kPi * t); };
  const Trajectory a = plain(201);
  const Trajectory b = warped(301, w);
  DtwOptions options;
  options.window = 0.05;  // 15 samples of the longer
  const Alignment al = cdmp::dtw_align(a, b, options);
  check_path_shape(al, 201, 301);
  for (const auto& [i, j] : al.path) {
    CHECK(std::abs(static_cast<double>(j) - static_cast<double>(i) * 1.5) <= 15.0);
  }
  options.window = 1.0;
  CHECK(cdmp::dtw_align(a, b, options).distance <= al.distance);
}

TEST_CASE("DTW refuses what it cannot align, naming the trajectories", "[alignment]") {
  const Trajectory a = plain(10);
  Trajectory b = plain(25);
  b.name = "long";
  // P = 1 allows slopes up to 2: 25 samples cannot follow 10.
  CHECK_THROWS_AS(cdmp::dtw_align(a, b), cdmp::DataError);
  CHECK_THROWS_WITH(cdmp::dtw_align(a, b), Catch::Contains("long") && Catch::Contains("slope"));
  DtwOptions options;
  options.slope = 0;
  CHECK_NOTHROW(cdmp::dtw_align(a, b, options));
  options.slope = 3;
  CHECK_THROWS_AS(cdmp::dtw_align(a, b, options), cdmp::UsageError);
  options = DtwOptions{};
  options.length_scale = 0.0;
  CHECK_THROWS_AS(cdmp::dtw_align(a, a, options), cdmp::UsageError);
  options = DtwOptions{};
  options.window = 0.0;
  CHECK_THROWS_AS(cdmp::dtw_align(a, a, options), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::dtw_align(Trajectory{}, a), cdmp::UsageError);
}

TEST_CASE("check_dtw_options refuses what dtw_align refuses, before any work", "[alignment]") {
  CHECK_NOTHROW(cdmp::check_dtw_options(DtwOptions{}));
  DtwOptions options;
  options.length_scale = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(cdmp::check_dtw_options(options), Catch::Contains("length scale"));
  options = DtwOptions{};
  options.length_scale = -0.1;
  CHECK_THROWS_AS(cdmp::check_dtw_options(options), cdmp::UsageError);
  options = DtwOptions{};
  options.window = 1.5;
  CHECK_THROWS_WITH(cdmp::check_dtw_options(options), Catch::Contains("window"));
  options = DtwOptions{};
  options.slope = -1;
  CHECK_THROWS_WITH(cdmp::check_dtw_options(options), Catch::Contains("slope"));
}

TEST_CASE("compare_trajectories with align: a re-timed copy differs in timing only",
          "[alignment][compare]") {
  // b plays the movement at w(t) = t + 0.15 sin(pi t), densely (5x a's samples, so that both
  // are matched on about a's count, matched_times): at equal time the two differ by tenths of a
  // radian, aligned by DTW by about what the movement travels in one of a's 10 ms steps.
  const auto w = [](double t) { return t + 0.15 * std::sin(kPi * t); };
  const Trajectory a = plain(201);
  const Trajectory b = warped(1001, w);
  const cdmp::Comparison timed = cdmp::compare_trajectories(a, b);
  cdmp::CompareOptions options;
  options.align = DtwOptions{};
  const cdmp::Comparison shaped = cdmp::compare_trajectories(a, b, options);
  REQUIRE(shaped.ts.size() == a.size());
  CHECK(shaped.ts == a.ts);
  CHECK(shaped.interpolated);
  INFO("timed max " << timed.orientation.max << " rad, aligned max " << shaped.orientation.max);
  CHECK(timed.orientation.max > 0.1);
  CHECK(shaped.orientation.max < 0.1 * timed.orientation.max);
  CHECK(shaped.position.max < 0.1 * timed.position.max);
  // Identical trajectories: the diagonal, 0 up to the rounding of Eq. 9 (acos near 1).
  const cdmp::Comparison self = cdmp::compare_trajectories(a, a, options);
  CHECK(self.orientation.max < 1e-7);
  CHECK(self.position.max == 0.0);
}

TEST_CASE("compare_trajectories with align ignores the time spans", "[alignment][compare]") {
  // b is a played twice as slowly over [0, 4]: it does not fit a's [0, 2] in time, yet has the
  // same shape; without align it would be compared on a's stamps (its first half only).
  const Trajectory a = plain(101);
  Trajectory b = plain(101);
  b.ts *= 2.0;
  cdmp::CompareOptions options;
  options.align = DtwOptions{};
  const cdmp::Comparison shaped = cdmp::compare_trajectories(a, b, options);
  CHECK(shaped.orientation.max < 1e-6);
  CHECK(shaped.position.max < 1e-9);
  CHECK(cdmp::compare_trajectories(a, b).orientation.max > 0.1);
}
