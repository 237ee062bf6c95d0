// Tests of cdmp/synthetic.hpp. Expected values come from independent constructions: Eigen's
// AngleAxis and slerp for the orientations, finite differences for every derivative.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>

#include "cdmp/error.hpp"
#include "cdmp/synthetic.hpp"

using namespace cdmp;
using namespace cdmp::synthetic;

namespace {

constexpr double kPi = 3.14159265358979323846;

double deg(double d) { return d * kPi / 180.0; }

// The rotation by angle_deg about axis, by Eigen (independent of cdmp's qexp).
Quat eigen_rotation(const Eigen::Vector3d& axis, double angle_deg) {
  return Quat(Eigen::AngleAxisd(deg(angle_deg), axis.normalized()));
}

// The full-angle rotation vector of q, by Eigen.
Eigen::Vector3d eigen_rotvec(const Quat& q) {
  const Eigen::AngleAxisd aa(q.w() < 0 ? Quat(-q.coeffs()) : q);
  return aa.angle() * aa.axis();
}

// The expected orientation at phase u: Eigen's slerp from q0 to the goal along the shorter arc.
Quat expected_q(const Quat& q0, const Quat& goal, double u) { return q0.slerp(min_jerk(u), goal); }

Eigen::VectorXd q1(double a) { return Eigen::VectorXd::Constant(1, a); }

}  // namespace

TEST_CASE("min_jerk: end points, symmetry and derivatives", "[synthetic]") {
  CHECK(min_jerk(0.0) == 0.0);
  CHECK(min_jerk(1.0) == 1.0);
  CHECK(min_jerk(0.5) == Approx(0.5).margin(1e-15));
  CHECK(min_jerk(-0.3) == 0.0);
  CHECK(min_jerk(1.7) == 1.0);
  CHECK(min_jerk_d1(0.0) == 0.0);
  CHECK(min_jerk_d1(1.0) == 0.0);
  CHECK(min_jerk_d2(0.0) == 0.0);
  CHECK(min_jerk_d2(1.0) == 0.0);
  CHECK(min_jerk_d1(0.5) == Approx(30.0 / 16.0));  // 30 u^2 (1-u)^2 at 1/2
  const double h = 1e-5;
  for (double u : {0.1, 0.25, 0.5, 0.63, 0.9}) {
    CHECK(min_jerk(u) + min_jerk(1.0 - u) == Approx(1.0));  // point symmetry about (1/2, 1/2)
    CHECK(min_jerk_d1(u) == Approx((min_jerk(u + h) - min_jerk(u - h)) / (2 * h)).epsilon(1e-8));
    CHECK(min_jerk_d2(u) ==
          Approx((min_jerk_d1(u + h) - min_jerk_d1(u - h)) / (2 * h)).epsilon(1e-7).margin(1e-8));
  }
}

TEST_CASE("slerp_trajectory: defaults are general and the paper's size", "[synthetic]") {
  const SlerpFamily family;
  CHECK(family.start.w() > 0.0);
  CHECK(family.start.norm() == Approx(1.0));
  CHECK(distance(family.start, quat_identity()) > 0.1);
  const Eigen::Vector3d n = family.axis.normalized();
  CHECK(n.cwiseAbs().maxCoeff() < 0.99);  // not a coordinate axis

  const Trajectory traj = slerp_trajectory(family, q1(30.0));
  REQUIRE(traj.size() == 1001);
  CHECK(traj.ts(0) == 0.0);
  CHECK(traj.ts(1000) == 2.0);
  CHECK(traj.ts(500) == 1.0);
  CHECK(traj.name == "truth");
  REQUIRE(traj.query.size() == 1);
  CHECK(traj.query(0) == 30.0);
  REQUIRE(traj.vs);
  REQUIRE(traj.as);
  REQUIRE(traj.omegas_world);
  REQUIRE(traj.domegas_world);
}

TEST_CASE("slerp_trajectory: start exact, goal reached, unit norm, on the great arc",
          "[synthetic]") {
  SlerpFamily family;
  family.rate_hz = 100.0;
  family.p_start = Eigen::Vector3d(0.4, -0.1, 0.3);
  family.translation = Eigen::Vector3d(0.05, 0.1, -0.2);
  family.position_per_query.col(0) = Eigen::Vector3d(0.001, -0.002, 0.0005);
  const Quat q0 = family.start;
  for (double angle : {0.0, 1e-9, 36.0, 90.0, -45.0, 179.0, 270.0}) {
    CAPTURE(angle);
    const Trajectory traj = slerp_trajectory(family, q1(angle), "x");
    const Quat goal = eigen_rotation(family.axis, angle) * q0;
    CHECK(distance(traj.qs.front(), q0) < 1e-15);
    CHECK(traj.qs.front().coeffs().isApprox(q0.coeffs(), 1e-15));
    CHECK(distance(traj.qs.back(), goal) < 1e-14);
    CHECK((traj.ps.row(0).transpose() - family.p_start).norm() == 0.0);
    const Eigen::Vector3d p_goal =
        family.p_start + family.translation + angle * family.position_per_query.col(0);
    CHECK((traj.ps.row(traj.size() - 1).transpose() - p_goal).norm() < 1e-14);
    double worst_norm = 0.0, worst_arc = 0.0;
    for (Eigen::Index j = 0; j < traj.size(); ++j) {
      const Quat& q = traj.qs[static_cast<std::size_t>(j)];
      worst_norm = std::max(worst_norm, std::abs(q.norm() - 1.0));
      const double u = traj.ts(j) / family.duration;
      worst_arc = std::max(worst_arc, distance(q, expected_q(q0, goal, u)));
    }
    CHECK(worst_norm < 1e-15);
    CHECK(worst_arc < 1e-12);
  }
}

TEST_CASE("slerp_trajectory: analytic derivatives match finite differences", "[synthetic]") {
  SlerpFamily family;
  family.duration = 1.5;
  family.rate_hz = 40.0;
  family.translation = Eigen::Vector3d(0.3, -0.2, 0.1);
  family.position_per_query.col(1) = Eigen::Vector3d(0.0, 0.001, 0.002);
  for (const Eigen::VectorXd& query : {q1(70.0), Eigen::VectorXd(Eigen::Vector2d(40.0, -25.0))}) {
    CAPTURE(query.transpose());
    const Trajectory traj = slerp_trajectory(family, query);
    Quat goal = eigen_rotation(family.axis, query(0)) * family.start;
    if (query.size() == 2) goal = eigen_rotation(family.axis2, query(1)) * goal;
    const Eigen::Vector3d dp = (traj.ps.row(traj.size() - 1) - traj.ps.row(0)).transpose();
    const double big_t = family.duration;
    auto q_at = [&](double t) { return expected_q(family.start, goal, t / big_t); };
    auto p_at = [&](double t) { return Eigen::Vector3d(min_jerk(t / big_t) * dp); };
    const double h = 1e-4;
    for (Eigen::Index j = 1; j + 1 < traj.size(); ++j) {
      const double t = traj.ts(j);
      CAPTURE(t);
      // omega_world: d/dt q = 1/2 (0, omega_world) q, so q(t+h) conj(q(t-h)) ~ exp(h omega).
      const Eigen::Vector3d omega_fd =
          eigen_rotvec(q_at(t + h) * q_at(t - h).conjugate()) / (2 * h);
      const Eigen::Vector3d omega = traj.omegas_world->row(j).transpose();
      CHECK((omega - omega_fd).norm() < 1e-6 * (1.0 + omega.norm()));
      const double h2 = 1e-3;
      const Eigen::Vector3d domega_fd = (eigen_rotvec(q_at(t + h2) * q_at(t).conjugate()) -
                                         eigen_rotvec(q_at(t) * q_at(t - h2).conjugate())) /
                                        (h2 * h2);
      const Eigen::Vector3d domega = traj.domegas_world->row(j).transpose();
      CHECK((domega - domega_fd).norm() < 1e-5 * (1.0 + domega.norm()));
      const Eigen::Vector3d v_fd = (p_at(t + h) - p_at(t - h)) / (2 * h);
      CHECK((traj.vs->row(j).transpose() - v_fd).norm() < 1e-7);
      const Eigen::Vector3d a_fd = (p_at(t + h2) - 2 * p_at(t) + p_at(t - h2)) / (h2 * h2);
      CHECK((traj.as->row(j).transpose() - a_fd).norm() < 1e-5);
    }
    // At rest at both ends.
    CHECK(traj.omegas_world->row(0).norm() == 0.0);
    CHECK(traj.omegas_world->row(traj.size() - 1).norm() == 0.0);
    CHECK(traj.vs->row(traj.size() - 1).norm() == 0.0);
  }
}

TEST_CASE("slerp_trajectory: the 2-D family rotates about axis, then axis2", "[synthetic]") {
  SlerpFamily family;
  family.rate_hz = 50.0;
  family.position_per_query.col(0) = Eigen::Vector3d(0.01, 0, 0);
  family.position_per_query.col(1) = Eigen::Vector3d(0, 0.02, 0);
  const Eigen::Vector2d s(35.0, 10.0);
  const Trajectory traj = slerp_trajectory(family, s);
  const Quat goal =
      eigen_rotation(family.axis2, 10.0) * eigen_rotation(family.axis, 35.0) * family.start;
  CHECK(distance(traj.qs.back(), goal) < 1e-14);
  // The order matters: the other order is a different orientation.
  const Quat swapped =
      eigen_rotation(family.axis, 35.0) * eigen_rotation(family.axis2, 10.0) * family.start;
  CHECK(distance(traj.qs.back(), swapped) > 1e-3);
  const Eigen::Vector3d p_goal(0.35, 0.2, 0.0);
  CHECK((traj.ps.row(traj.size() - 1).transpose() - p_goal).norm() < 1e-14);
  // Second angle 0 is the 1-D family.
  const Trajectory flat = slerp_trajectory(family, Eigen::Vector2d(35.0, 0.0));
  const Trajectory one = slerp_trajectory(family, q1(35.0));
  CHECK(distance(flat.qs.back(), one.qs.back()) < 1e-15);
}

TEST_CASE("slerp_trajectory: bad requests are UsageErrors", "[synthetic]") {
  SlerpFamily family;
  CHECK_THROWS_AS(slerp_trajectory(family, Eigen::VectorXd()), UsageError);
  CHECK_THROWS_AS(slerp_trajectory(family, Eigen::Vector3d(1, 2, 3)), UsageError);
  CHECK_THROWS_AS(slerp_trajectory(family, q1(std::nan(""))), UsageError);
  SlerpFamily zero_axis = family;
  zero_axis.axis = Eigen::Vector3d::Zero();
  CHECK_THROWS_AS(slerp_trajectory(zero_axis, q1(10.0)), UsageError);
  SlerpFamily no_time = family;
  no_time.duration = 0.0;
  CHECK_THROWS_AS(slerp_trajectory(no_time, q1(10.0)), UsageError);
  SlerpFamily no_rate = family;
  no_rate.rate_hz = -1.0;
  CHECK_THROWS_AS(slerp_trajectory(no_rate, q1(10.0)), UsageError);
  SlerpFamily zero_start = family;
  zero_start.start = quat_wxyz(0, 0, 0, 0);
  CHECK_THROWS_AS(slerp_trajectory(zero_start, q1(10.0)), UsageError);
}

TEST_CASE("demo_name and linspace", "[synthetic]") {
  CHECK(demo_name(0, 11) == "demo_00");
  CHECK(demo_name(10, 11) == "demo_10");
  CHECK(demo_name(3, 5) == "demo_03");
  CHECK(demo_name(7, 100) == "demo_07");
  CHECK(demo_name(7, 101) == "demo_007");
  const std::vector<double> v = linspace(0.0, 90.0, 11);
  REQUIRE(v.size() == 11);
  for (std::size_t i = 0; i < v.size(); ++i)
    CHECK(v[i] == 9.0 * static_cast<double>(i));  // exact: integers in, integers out
  CHECK(v.back() == 90.0);
  CHECK(linspace(5.0, 7.0, 1) == std::vector<double>{5.0});
  CHECK(linspace(-45.0, 45.0, 5) == std::vector<double>{-45.0, -22.5, 0.0, 22.5, 45.0});
  const std::vector<double> w = linspace(0.1, 0.7, 7);
  for (std::size_t i = 0; i < w.size(); ++i)
    CHECK(w[i] == Approx(0.1 * (1.0 + static_cast<double>(i))));
  CHECK_THROWS_AS(linspace(0.0, 1.0, 0), UsageError);
}

TEST_CASE("slerp_database: demos at evenly spread queries, each its exact trajectory",
          "[synthetic]") {
  SlerpFamily family;
  family.rate_hz = 50.0;
  DatabaseSpec spec;
  const Database db = slerp_database(family, spec);
  REQUIRE(db.size() == 11);
  for (std::size_t i = 0; i < db.size(); ++i) {
    CAPTURE(i);
    CHECK(db[i].name == demo_name(i, 11));
    REQUIRE(db[i].query.size() == 1);
    CHECK(db[i].query(0) == 9.0 * static_cast<double>(i));
    const Trajectory truth = slerp_trajectory(family, db[i].query);
    CHECK(db[i].ts == truth.ts);
    CHECK(db[i].ps == truth.ps);
    for (std::size_t j = 0; j < truth.qs.size(); ++j) {
      REQUIRE(db[i].qs[j].coeffs() == truth.qs[j].coeffs());
    }
    CHECK(db[i].omegas_world);
    const Quat goal = eigen_rotation(family.axis, 9.0 * static_cast<double>(i)) * family.start;
    CHECK(distance(db[i].qs.back(), goal) < 1e-14);
  }

  spec.count = 3;
  spec.count2 = 2;
  spec.angle_min = -10.0;
  spec.angle_max = 10.0;
  spec.angle2_min = 5.0;
  spec.angle2_max = 15.0;
  spec.derivatives = false;
  const Database grid = slerp_database(family, spec);
  REQUIRE(grid.size() == 6);
  const double expect[6][2] = {{-10, 5}, {-10, 15}, {0, 5}, {0, 15}, {10, 5}, {10, 15}};
  for (std::size_t i = 0; i < 6; ++i) {
    CAPTURE(i);
    REQUIRE(grid[i].query.size() == 2);
    CHECK(grid[i].query(0) == Approx(expect[i][0]).margin(1e-13));
    CHECK(grid[i].query(1) == Approx(expect[i][1]).margin(1e-13));
    CHECK(grid[i].name == demo_name(i, 6));
    CHECK_FALSE(grid[i].vs);
    CHECK_FALSE(grid[i].omegas_world);
  }
}

TEST_CASE("slerp_database: noise is seeded, sized as asked, and drops derivatives", "[synthetic]") {
  SlerpFamily family;
  family.rate_hz = 250.0;
  DatabaseSpec spec;
  spec.count = 3;
  spec.noise.orientation_rad = 0.01;
  spec.noise.position_m = 0.002;
  spec.seed = 7;
  const Database a = slerp_database(family, spec);
  const Database b = slerp_database(family, spec);
  spec.seed = 8;
  const Database c = slerp_database(family, spec);
  REQUIRE(a.size() == 3);
  bool all_equal = true, any_equal_c = false;
  for (std::size_t j = 0; j < a[1].qs.size(); ++j) {
    all_equal =
        all_equal && a[1].qs[j].coeffs() == b[1].qs[j].coeffs() &&
        a[1].ps.row(static_cast<Eigen::Index>(j)) == b[1].ps.row(static_cast<Eigen::Index>(j));
    any_equal_c = any_equal_c || a[1].qs[j].coeffs() == c[1].qs[j].coeffs();
  }
  CHECK(all_equal);
  CHECK_FALSE(any_equal_c);
  CHECK_FALSE(a[1].vs);
  CHECK_FALSE(a[1].as);
  CHECK_FALSE(a[1].omegas_world);
  CHECK_FALSE(a[1].domegas_world);

  // The size of the noise: a rotation vector with 3 components of sigma has mean squared angle
  // 3 sigma^2; positions likewise. 3 x 501 samples give a few percent of statistical spread.
  double sum_angle2 = 0.0, sum_p2 = 0.0, worst_norm = 0.0;
  double n = 0.0;
  for (const Trajectory& demo : a) {
    const Trajectory truth = slerp_trajectory(family, demo.query);
    for (std::size_t j = 0; j < demo.qs.size(); ++j) {
      const double d = distance(demo.qs[j], truth.qs[j]);
      sum_angle2 += d * d;
      sum_p2 +=
          (demo.ps.row(static_cast<Eigen::Index>(j)) - truth.ps.row(static_cast<Eigen::Index>(j)))
              .squaredNorm();
      worst_norm = std::max(worst_norm, std::abs(demo.qs[j].norm() - 1.0));
      n += 1.0;
    }
  }
  CHECK(std::sqrt(sum_angle2 / (3.0 * n)) == Approx(0.01).epsilon(0.05));
  CHECK(std::sqrt(sum_p2 / (3.0 * n)) == Approx(0.002).epsilon(0.05));
  CHECK(worst_norm < 1e-15);
}

TEST_CASE("Gaussian: standard normal moments and repeatable", "[synthetic]") {
  Gaussian g(123), same(123);
  double sum = 0.0, sum2 = 0.0;
  const int n = 200000;
  bool repeated = true;
  for (int i = 0; i < n; ++i) {
    const double x = g();
    repeated = repeated && x == same();
    sum += x;
    sum2 += x * x;
  }
  CHECK(repeated);
  CHECK(std::abs(sum / n) < 5.0 / std::sqrt(n));  // 5 standard errors of the mean
  CHECK(sum2 / n == Approx(1.0).epsilon(0.02));
  NoiseSpec bad;
  bad.position_m = -1.0;
  Trajectory t = slerp_trajectory(SlerpFamily{}, q1(1.0));
  CHECK_THROWS_AS(add_noise(t, bad, g), UsageError);
}

TEST_CASE("valve_trajectory: starts at the query angle, ends in the common pose", "[synthetic]") {
  ValveFamily family;
  family.rate_hz = 100.0;
  const Quat plane = family.plane.normalized();
  const Eigen::Vector3d axis = plane * Eigen::Vector3d::UnitZ();
  auto pose_at = [&](double angle_deg) {  // independent: Eigen's AngleAxis in the valve frame
    const Quat q = plane * Quat(Eigen::AngleAxisd(deg(angle_deg), Eigen::Vector3d::UnitZ())) *
                   family.grasp.normalized();
    const Eigen::Vector3d p =
        family.center + family.radius * (plane * Eigen::Vector3d(std::cos(deg(angle_deg)),
                                                                 std::sin(deg(angle_deg)), 0));
    return std::make_pair(q, p);
  };
  const auto [q_end, p_end] = pose_at(family.end_angle);
  for (double s : {-45.0, 0.0, 22.5}) {
    CAPTURE(s);
    const Trajectory traj = valve_trajectory(family, q1(s));
    REQUIRE(traj.size() == 301);
    CHECK(traj.ts(300) == 3.0);
    const auto [q_start, p_start] = pose_at(s);
    CHECK(distance(traj.qs.front(), q_start) < 1e-14);
    CHECK((traj.ps.row(0).transpose() - p_start).norm() < 1e-14);
    CHECK(distance(traj.qs.back(), q_end) < 1e-14);
    CHECK((traj.ps.row(300).transpose() - p_end).norm() < 1e-14);
    // The hand turns about the valve's axis by end - start, and stays on the handle's circle.
    CHECK(distance(traj.qs.front(), traj.qs.back()) == Approx(deg(family.end_angle - s)));
    for (Eigen::Index j = 0; j < traj.size(); ++j) {
      const Eigen::Vector3d d = traj.ps.row(j).transpose() - family.center;
      REQUIRE(d.norm() == Approx(family.radius));
      REQUIRE(std::abs(d.dot(axis)) < 1e-14);
    }
    // Derivatives against finite differences of the samples themselves (step 1/100 s).
    const double h = traj.ts(1) - traj.ts(0);
    for (Eigen::Index j = 1; j + 1 < traj.size(); ++j) {
      const auto jj = static_cast<std::size_t>(j);
      const Eigen::Vector3d omega_fd =
          eigen_rotvec(traj.qs[jj + 1] * traj.qs[jj - 1].conjugate()) / (2 * h);
      const Eigen::Vector3d omega = traj.omegas_world->row(j).transpose();
      REQUIRE((omega - omega_fd).norm() < 2e-3 * (1.0 + omega.norm()));
      const Eigen::Vector3d v_fd = (traj.ps.row(j + 1) - traj.ps.row(j - 1)).transpose() / (2 * h);
      REQUIRE((traj.vs->row(j).transpose() - v_fd).norm() < 1e-3);
      const Eigen::Vector3d a_fd =
          (traj.ps.row(j + 1) - 2 * traj.ps.row(j) + traj.ps.row(j - 1)).transpose() / (h * h);
      REQUIRE((traj.as->row(j).transpose() - a_fd).norm() < 1e-2);
    }
  }
  CHECK_THROWS_AS(valve_trajectory(family, Eigen::Vector2d(1, 2)), UsageError);
}

TEST_CASE("valve_database: human variation, seeded, and without it the demos are the truth",
          "[synthetic]") {
  ValveFamily family;
  family.rate_hz = 100.0;
  ValveSpec spec;
  const Database a = valve_database(family, spec);
  const Database b = valve_database(family, spec);
  spec.seed = 3;
  const Database c = valve_database(family, spec);
  REQUIRE(a.size() == 5);
  bool durations_differ = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CAPTURE(i);
    CHECK(a[i].name == demo_name(i, 5));
    CHECK(a[i].query(0) == spec.angles[i]);
    CHECK_FALSE(a[i].omegas_world);
    REQUIRE(a[i].size() == b[i].size());
    CHECK(a[i].ps == b[i].ps);
    CHECK(a[i].duration() != c[i].duration());
    CHECK(a[i].duration() > 0.5 * family.duration);
    durations_differ = durations_differ || a[i].duration() != a[0].duration();
    // Close to the truth (tremor, noise, other timing), but not equal to it.
    const Trajectory truth = valve_trajectory(family, a[i].query);
    CHECK(distance(a[i].qs.front(), truth.qs.front()) < 0.05);
    CHECK(distance(a[i].qs.back(), truth.qs.back()) < 0.05);
    CHECK(distance(a[i].qs.back(), truth.qs.back()) > 0.0);
  }
  CHECK(durations_differ);

  ValveSpec none;
  none.variation = HumanVariation{0.0, 0.0, 0.0, 0.0, 9.0};
  none.noise = NoiseSpec{};
  const Database exact = valve_database(family, none);
  for (std::size_t i = 0; i < exact.size(); ++i) {
    const Trajectory truth = valve_trajectory(family, exact[i].query);
    REQUIRE(exact[i].size() == truth.size());
    REQUIRE(exact[i].omegas_world);
    double worst = 0.0;
    for (std::size_t j = 0; j < truth.qs.size(); ++j) {
      worst = std::max(worst, distance(exact[i].qs[j], truth.qs[j]));
    }
    CHECK(worst < 1e-14);
    CHECK(exact[i].ps == truth.ps);
  }
  ValveSpec bad;
  bad.variation.tremor_hz = -1.0;
  CHECK_THROWS_AS(valve_database(family, bad), UsageError);
}
