// Tests of cdmp/compare.hpp. Expected distances are built in: a known rotation offset, a known
// position offset, motions that SLERP and linear interpolation reproduce exactly.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>

#include "cdmp/compare.hpp"
#include "cdmp/error.hpp"

using namespace cdmp;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A rotation about a fixed axis at constant rate plus a straight line at constant speed,
// sampled at `ts`: SLERP and linear interpolation between any two samples are exact for it.
Trajectory uniform_motion(const Eigen::VectorXd& ts, const std::string& name = "m") {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Quat q0(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()));
  Trajectory traj;
  traj.name = name;
  traj.ts = ts;
  traj.ps.resize(ts.size(), 3);
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    traj.qs.push_back(Quat(Eigen::AngleAxisd(0.9 * ts(j), axis)) * q0);  // 0.9 rad/s
    traj.ps.row(j) =
        Eigen::RowVector3d(0.1, 0.2, 0.3) + ts(j) * Eigen::RowVector3d(0.05, -0.1, 0.02);
  }
  return traj;
}

Eigen::VectorXd uniform_ts(double t0, double t1, Eigen::Index n) {
  return Eigen::VectorXd::LinSpaced(n, t0, t1);
}

// Stamps from t0 to t1 with uneven steps (fixed pattern, no randomness needed).
Eigen::VectorXd uneven_ts(double t0, double t1, Eigen::Index n) {
  Eigen::VectorXd ts(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double u = static_cast<double>(j) / static_cast<double>(n - 1);
    ts(j) = t0 + (t1 - t0) * (u + 0.3 * std::sin(kPi * u) * u * (1.0 - u));
  }
  return ts;
}

}  // namespace

TEST_CASE("distance_stats of a known series", "[compare]") {
  const Eigen::Vector4d ts(0.0, 0.5, 1.0, 1.5);
  const Eigen::Vector4d ds(1.0, 4.0, 3.0, 2.0);
  const DistanceStats s = distance_stats(ts, ds);
  CHECK(s.max == 4.0);
  CHECK(s.t_at_max == 0.5);
  CHECK(s.mean == 2.5);
  CHECK(s.rms == Approx(std::sqrt(30.0 / 4.0)));
  CHECK(s.final == 2.0);
  CHECK_THROWS_AS(distance_stats(Eigen::VectorXd(), Eigen::VectorXd()), DataError);
}

TEST_CASE("compare: identical trajectories are at distance 0", "[compare]") {
  const Trajectory a = uniform_motion(uniform_ts(0.0, 2.0, 201));
  const Comparison c = compare_trajectories(a, a);
  CHECK_FALSE(c.interpolated);
  REQUIRE(c.ts.size() == 201);
  CHECK(c.orientation.max < 1e-15);
  CHECK(c.position.max == 0.0);
  CHECK(c.name == "m");
}

TEST_CASE("compare: a constant rotation offset gives that angle, a sign flip gives 0",
          "[compare]") {
  const Trajectory a = uniform_motion(uniform_ts(0.0, 1.0, 51));
  const Eigen::Vector3d axis = Eigen::Vector3d(-0.2, 0.9, 0.4).normalized();
  for (double angle : {1e-12, 1e-6, 0.3, 2.0, kPi - 1e-6}) {
    CAPTURE(angle);
    const Quat offset(Eigen::AngleAxisd(angle, axis));
    Trajectory world = a, body = a, flipped = a;
    const Eigen::RowVector3d dp(0.01, -0.02, 0.02);  // |dp| = 0.03 m
    for (std::size_t j = 0; j < a.qs.size(); ++j) {
      world.qs[j] = offset * a.qs[j];
      body.qs[j] = a.qs[j] * offset;
      flipped.qs[j] = Quat(-world.qs[j].coeffs());
      world.ps.row(static_cast<Eigen::Index>(j)) += dp;
    }
    for (const Trajectory* b : {&world, &body, &flipped}) {
      const Comparison c = compare_trajectories(a, *b);
      CHECK(std::abs(c.orientation.max - angle) < 1e-12 * std::max(1.0, angle) + 4e-16);
      CHECK(c.orientation.max - c.orientation.mean < 1e-12);
      CHECK(std::abs(c.orientation.rms - angle) < 1e-12);
      CHECK(std::abs(c.orientation.final - angle) < 1e-12);
    }
    const Comparison c = compare_trajectories(a, world);
    CHECK(c.position.max == Approx(0.03).epsilon(1e-12));
    CHECK(c.position.mean == Approx(0.03).epsilon(1e-12));
    // The sign of each quaternion alone never matters.
    Trajectory negated = a;
    for (Quat& q : negated.qs) q = Quat(-q.coeffs());
    CHECK(compare_trajectories(a, negated).orientation.max < 1e-15);
    CHECK(compare_trajectories(negated, a).orientation.max < 1e-15);
  }
}

TEST_CASE("compare: the second is interpolated onto the first's time stamps", "[compare]") {
  const Trajectory a = uniform_motion(uniform_ts(0.0, 2.0, 401));
  const Trajectory b = uniform_motion(uneven_ts(0.0, 2.0, 23));
  const Comparison c = compare_trajectories(a, b);
  CHECK(c.interpolated);
  REQUIRE(c.ts.size() == a.size());
  CHECK(c.ts == a.ts);
  CHECK(c.orientation.max < 1e-13);
  CHECK(c.position.max < 1e-14);
  // The other way round, a sparse first one read off a dense second one.
  const Comparison back = compare_trajectories(b, a);
  REQUIRE(back.ts.size() == b.size());
  CHECK(back.orientation.max < 1e-13);
  CHECK(back.position.max < 1e-14);

  // A real offset is measured through the interpolation.
  Trajectory shifted = uniform_motion(uneven_ts(0.0, 2.0, 23));
  const Quat offset(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()));
  for (Quat& q : shifted.qs) q = offset * q;
  const Comparison off = compare_trajectories(a, shifted);
  CHECK(off.orientation.max == Approx(0.01).epsilon(1e-10));
  CHECK(off.orientation.mean == Approx(0.01).epsilon(1e-10));
}

TEST_CASE("compare: coverage of the first's time span", "[compare]") {
  const Trajectory a = uniform_motion(uniform_ts(0.0, 2.0, 201));
  const Trajectory half = uniform_motion(uniform_ts(0.0, 1.0, 50));
  CHECK_THROWS_AS(compare_trajectories(a, half, {}, "b.csv"), DataError);
  try {
    compare_trajectories(a, half, {}, "b.csv");
  } catch (const DataError& e) {
    CHECK(e.where() == "b.csv");
    CHECK_THAT(e.what(), Catch::Contains("does not cover"));
  }

  CompareOptions overlap;
  overlap.overlap_only = true;
  const Comparison c = compare_trajectories(a, half, overlap, "b.csv");
  REQUIRE(c.ts.size() == 101);  // t = 0, 0.01, ..., 1.0
  CHECK(c.ts(c.ts.size() - 1) == Approx(1.0));
  CHECK(c.orientation.max < 1e-13);

  const Trajectory later = uniform_motion(uniform_ts(3.0, 4.0, 11));
  CHECK_THROWS_AS(compare_trajectories(a, later, overlap, "b.csv"), DataError);

  // Falling short by less than the tolerance is accepted; the end sample is held.
  const Trajectory almost = uniform_motion(uniform_ts(1e-9, 2.0 - 1e-9, 77));
  const Comparison held = compare_trajectories(a, almost);
  CHECK(held.ts.size() == a.size());
  CHECK(held.orientation.max < 1e-8);
  CompareOptions strict;
  strict.time_tolerance = 1e-12;
  CHECK_THROWS_AS(compare_trajectories(a, almost, strict), DataError);
}

TEST_CASE("compare_databases: one demo each, or per demo name", "[compare]") {
  const Eigen::VectorXd ts = uniform_ts(0.0, 1.0, 21);
  const Database one_a = {uniform_motion(ts, "x")};
  const Database one_b = {uniform_motion(ts, "y")};
  REQUIRE(compare_databases(one_a, one_b).size() == 1);

  Trajectory moved = uniform_motion(ts, "d1");
  for (Eigen::Index j = 0; j < moved.size(); ++j) moved.ps(j, 0) += 0.5;
  const Database a = {uniform_motion(ts, "d0"), uniform_motion(ts, "d1")};
  const Database b = {moved, uniform_motion(ts, "d0")};  // other order
  const std::vector<Comparison> cs = compare_databases(a, b, {}, "a.h5", "b.h5");
  REQUIRE(cs.size() == 2);
  CHECK(cs[0].name == "d0");
  CHECK(cs[0].position.max == 0.0);
  CHECK(cs[1].name == "d1");
  CHECK(cs[1].position.max == Approx(0.5));

  const PooledStats pooled = pool(cs);
  CHECK(pooled.samples == 42);
  CHECK(pooled.position.max == Approx(0.5));
  CHECK(pooled.name_at_max_m == "d1");
  CHECK(pooled.position.mean == Approx(0.25));
  CHECK(pooled.position.rms == Approx(std::sqrt(0.125)));
  CHECK(pooled.position.final == Approx(0.5));
  CHECK_THROWS_AS(pool({}), DataError);

  const Database other = {uniform_motion(ts, "d0"), uniform_motion(ts, "d2")};
  try {
    compare_databases(a, other, {}, "a.h5", "b.h5");
    FAIL("mismatched demo names were accepted");
  } catch (const DataError& e) {
    CHECK(e.where() == "b.h5");
    CHECK_THAT(e.what(), Catch::Contains("'d1'"));
  }
  CHECK_THROWS_AS(compare_databases(a, one_b), DataError);
  CHECK_THROWS_AS(compare_databases(Database{}, one_b), DataError);
}

TEST_CASE("compare: distances near the largest double do not overflow", "[compare]") {
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
  Trajectory a = uniform_motion(ts);
  Trajectory b = uniform_motion(ts);
  a.ps.setConstant(1e308);
  b.ps.setZero();
  // |(1e308, 1e308, 1e308)| = sqrt(3) 1e308, finite, though its square is not.
  const double expected = std::sqrt(3.0) * 1e308;
  const cdmp::Comparison c = cdmp::compare_trajectories(a, b, {}, "b");
  CHECK(c.position.max == Approx(expected).epsilon(1e-15));
  CHECK(c.position.rms == Approx(expected).epsilon(1e-15));
  CHECK(c.position.mean == Approx(expected).epsilon(1e-15));
  const cdmp::PooledStats pooled = cdmp::pool({c, c});
  CHECK(pooled.position.rms == Approx(expected).epsilon(1e-15));
  CHECK(pooled.position.mean == Approx(expected).epsilon(1e-15));
}
