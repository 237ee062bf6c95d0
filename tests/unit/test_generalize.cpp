// Tests of cdmp/generalize.hpp: the paper's simulation (Sec. V-A) against the exact minimum-jerk
// SLERP trajectories, computed here independently of the code under test; the locally linear
// model at the edges; a 2-D family with positions; the end of a generalized movement at rest;
// the errors a user can make. The [.table] test prints the table of the report.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "cdmp/alignment.hpp"
#include "cdmp/compare.hpp"
#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/generalize.hpp"
#include "cdmp/rollout.hpp"
#include "cdmp/synthetic.hpp"
#include "dmp_test_support.hpp"

using namespace cdmp;

namespace {

constexpr double kDeg = M_PI / 180.0;

// The exact family, written out here (not taken from the code under test): start q0, goal
// g = R(axis2, s1) R(axis, s0) q0, q(t) = slerp(q0, g, m(t / T)) with the minimum-jerk m;
// p(t) = p0 + m(t / T) (p_goal - p0).
double mj(double u) {
  const double v = std::clamp(u, 0.0, 1.0);
  return v * v * v * (10.0 - 15.0 * v + 6.0 * v * v);
}
Quat truth_goal(const synthetic::SlerpFamily& f, const Eigen::VectorXd& s) {
  Quat g = from_rotation_vector(s(0) * kDeg * f.axis.normalized()) * f.start.normalized();
  if (s.size() > 1) g = from_rotation_vector(s(1) * kDeg * f.axis2.normalized()) * g;
  return g;
}
Quat truth_q(const synthetic::SlerpFamily& f, const Eigen::VectorXd& s, double duration, double t) {
  return slerp(f.start.normalized(), truth_goal(f, s), mj(t / duration));
}
Eigen::Vector3d truth_p(const synthetic::SlerpFamily& f, const Eigen::VectorXd& s, double duration,
                        double t) {
  const Eigen::Vector3d goal =
      f.p_start + f.translation + f.position_per_query.leftCols(s.size()) * s;
  return f.p_start + mj(t / duration) * (goal - f.p_start);
}

struct Errors {
  double sampled = 0.0;   // Eq. 26 sampled at servo rate vs truth, max rad
  double blended = 0.0;   // the same blended into start and goal: the re-fit's data
  double rollout = 0.0;   // rollout of the output DMP at 1 ms vs truth, max rad
  double position = 0.0;  // m
  double unit = 0.0;      // max | |q| - 1 | over sampled and rollout
};

Errors evaluate(const PreparedDatabase& db, const synthetic::SlerpFamily& f,
                const Eigen::VectorXd& s, const GeneralizeOptions& options) {
  GeneralizeDiagnostics diag;
  const CartesianDmp dmp = generalize(db, s, options, "q", -1, &diag);
  Errors e;
  const double duration = f.duration;
  for (std::size_t j = 0; j < diag.qs.size(); ++j) {
    const double t = diag.ts(static_cast<Eigen::Index>(j));
    e.sampled = std::max(e.sampled, distance(diag.qs[j], truth_q(f, s, duration, t)));
    e.blended = std::max(e.blended, distance(diag.qs_blended[j], truth_q(f, s, duration, t)));
    e.unit = std::max(e.unit, std::abs(diag.qs[j].norm() - 1.0));
  }
  RunOptions run;
  run.dt = 0.001;
  const Trajectory r = rollout(dmp, run);
  for (Eigen::Index j = 0; j < r.size(); ++j) {
    const double t = r.ts(j);
    const auto ju = static_cast<std::size_t>(j);
    e.rollout = std::max(e.rollout, distance(r.qs[ju], truth_q(f, s, duration, t)));
    e.position =
        std::max(e.position, (r.ps.row(j).transpose() - truth_p(f, s, duration, t)).norm());
    e.unit = std::max(e.unit, std::abs(r.qs[ju].norm() - 1.0));
  }
  return e;
}

synthetic::SlerpFamily paper_family() { return synthetic::SlerpFamily{}; }

Database paper_database(const synthetic::SlerpFamily& f) {
  synthetic::DatabaseSpec spec;  // 11 demos, 0..90 degrees
  return synthetic::slerp_database(f, spec);
}

PrepareOptions paper_prepare() {
  PrepareOptions p;
  p.fit.n_basis = 30;  // the paper-size DMP of the performance target
  return p;
}

const PreparedDatabase& paper_prepared() {
  static const PreparedDatabase db(paper_database(paper_family()), paper_prepare(), "paper");
  return db;
}

// A 2-D family with positions: goals rotate about two axes and move with the query.
synthetic::SlerpFamily grid_family() {
  synthetic::SlerpFamily f;
  f.translation = Eigen::Vector3d(0.3, -0.1, 0.2);
  f.position_per_query.col(0) = Eigen::Vector3d(0.004, 0.001, 0.0);  // m per degree
  f.position_per_query.col(1) = Eigen::Vector3d(-0.001, 0.003, 0.002);
  return f;
}

// Its database: a 5 x 5 grid of queries 0..40 degrees in both dimensions.
const PreparedDatabase& grid_prepared() {
  static const PreparedDatabase db = [] {
    synthetic::DatabaseSpec spec;
    spec.count = 5;
    spec.count2 = 5;
    spec.angle_max = 40.0;
    spec.angle2_max = 40.0;
    return PreparedDatabase(synthetic::slerp_database(grid_family(), spec), paper_prepare(),
                            "grid");
  }();
  return db;
}

Eigen::VectorXd q1(double v) { return Eigen::VectorXd::Constant(1, v); }

}  // namespace

TEST_CASE("default bandwidth is twice the query spacing", "[generalize]") {
  CHECK(paper_prepared().default_bandwidth() == Approx(18.0).epsilon(1e-12));
}

TEST_CASE("paper simulation, locally constant, default bandwidth: interior <= 1e-3 rad",
          "[generalize]") {
  const auto& db = paper_prepared();
  const auto f = paper_family();
  GeneralizeOptions options;
  for (int i = 1; i < 9; ++i) {  // the 8 interior midpoints
    const Errors e = evaluate(db, f, q1(9.0 * i + 4.5), options);
    INFO("query " << 9.0 * i + 4.5);
    CHECK(e.rollout <= 1e-3);
    CHECK(e.unit <= 1e-12);
  }
}

TEST_CASE("paper simulation, locally linear: every query <= 1e-3 rad, edges within 2x",
          "[generalize]") {
  const auto& db = paper_prepared();
  const auto f = paper_family();
  for (const double factor : {1.5, 2.0, 3.0}) {
    GeneralizeOptions options;
    options.local_model = lwr::LocalModel::linear;
    options.bandwidth = factor * 9.0;
    double interior = 0.0, edge = 0.0;
    for (int i = 0; i < 10; ++i) {
      const Errors e = evaluate(db, f, q1(9.0 * i + 4.5), options);
      INFO("factor " << factor << " query " << 9.0 * i + 4.5);
      CHECK(e.rollout <= 1e-3);
      CHECK(e.unit <= 1e-12);
      (i == 0 || i == 9 ? edge : interior) =
          std::max(i == 0 || i == 9 ? edge : interior, e.rollout);
    }
    INFO("factor " << factor);
    CHECK(edge <= 2.0 * interior);
  }
}

TEST_CASE("the locally constant model is biased at the edge where the linear one is not",
          "[generalize]") {
  const auto& db = paper_prepared();
  const auto f = paper_family();
  GeneralizeOptions constant, linear;
  constant.bandwidth = linear.bandwidth = 27.0;
  linear.local_model = lwr::LocalModel::linear;
  const double ec = evaluate(db, f, q1(4.5), constant).rollout;
  const double el = evaluate(db, f, q1(4.5), linear).rollout;
  CHECK(ec > 3.0 * el);
}

// The largest distance to the goal after tau, running to 3 tau, and the distance at 3 tau.
static std::pair<double, double> after_tau(const CartesianDmp& dmp) {
  RunOptions run;
  run.dt = 0.001;
  run.end_time = 3.0 * dmp.tau;
  const Trajectory r = rollout(dmp, run);
  double worst = 0.0, last = 0.0;
  for (Eigen::Index j = 0; j < r.size(); ++j) {
    if (r.ts(j) < dmp.tau - 1e-12) continue;
    last = distance(r.qs[static_cast<std::size_t>(j)], dmp.goal_o);
    worst = std::max(worst, last);
  }
  return {worst, last};
}

TEST_CASE("a generalized DMP run past tau comes to rest at its goal like a fitted one",
          "[generalize]") {
  // Baseline: the DMP fitted (same N) to the exact trajectory at the query, run past tau the
  // same way. The generalized DMP must not wander further from its goal after tau.
  const auto& db = paper_prepared();
  const auto f = paper_family();
  for (const auto model : {lwr::LocalModel::constant, lwr::LocalModel::linear}) {
    for (const double s : {4.5, 40.5, 85.5, 30.0}) {
      GeneralizeOptions options;
      options.local_model = model;
      const auto gen = after_tau(generalize(db, q1(s), options));
      auto f1 = f;
      f1.rate_hz = 1000.0;
      const auto base = after_tau(fit(synthetic::slerp_trajectory(f1, q1(s)), paper_prepare().fit));
      INFO("query " << s << " generalized " << gen.first << " fitted to truth " << base.first);
      // 8.5e-5 rad allows for the generalization error itself (the most, 7.8e-5, at the edge
      // query 4.5 of the locally constant model with the default 5 % blend; 3.5e-5 with 10 %,
      // whose end blend is less steep but costs 7.4e-5 rad inside the movement); a re-fit on
      // [0, tau] only wandered 3.5e-4 to 6e-4 rad from the goal here.
      CHECK(gen.first <= 2.0 * base.first + 8.5e-5);
      CHECK(gen.second <= 1e-5);
    }
  }
}

TEST_CASE("at a demo's own query with only that demo in the kernel, the demo comes back",
          "[generalize]") {
  const auto& db = paper_prepared();
  const auto f = paper_family();
  GeneralizeOptions options;
  options.bandwidth = 4.0;  // less than the spacing: one demo
  const Errors e = evaluate(db, f, q1(36.0), options);
  CHECK(e.rollout <= 1e-3);
  const CartesianDmp dmp = generalize(db, q1(36.0), options);
  CHECK(dmp.tau == db.demo_dmp(4).tau);
  CHECK(distance(dmp.goal_o, db.demo_dmp(4).goal_o) < 1e-15);
}

TEST_CASE("the diagnostics give the difference vectors of Eq. 19 and the r(x) of Eq. 21",
          "[generalize]") {
  const auto& db = paper_prepared();
  const auto f = paper_family();
  GeneralizeOptions options;  // bandwidth 18 deg: the demos at 27, 36, 45 and 54 deg
  GeneralizeDiagnostics diag;
  const CartesianDmp dmp = generalize(db, q1(40.5), options, "q", -1, &diag);
  REQUIRE(diag.neighbours.size() == 4);
  REQUIRE(diag.differences.size() == diag.neighbours.size());
  const Eigen::Index k = diag.nearest;
  const double angle_k = db.queries()(0, k);
  for (std::size_t i = 0; i < diag.neighbours.size(); ++i) {
    const auto& d = diag.differences[i];
    const double angle_i = db.queries()(0, diag.neighbours[i].index);
    INFO("demo at " << angle_i << " deg, nearest at " << angle_k << " deg");
    REQUIRE(d.ts.size() == 1001);  // 2 s at 500 Hz
    REQUIRE(d.xs.size() == d.ts.size());
    REQUIRE(d.rs.rows() == d.ts.size());
    // Against the exact family (written out above, not the code under test): r_ij is the
    // half-angle log from the nearest demo to demo i at equal time (equal durations), to within
    // the nearest demo's fit error; at the end it is half their angle apart.
    double worst = 0.0;
    for (Eigen::Index j = 0; j < d.ts.size(); ++j) {
      const double t = d.ts(j);
      CHECK(d.xs(j) == Approx(phase(t, f.duration, 2.0)).epsilon(1e-12));
      const Eigen::Vector3d exact = log_difference(truth_q(f, q1(angle_i), f.duration, t),
                                                   truth_q(f, q1(angle_k), f.duration, t));
      worst = std::max(worst, (d.rs.row(j).transpose() - exact).norm());
    }
    CHECK(worst < 1e-3);
    CHECK(2.0 * d.rs.row(d.rs.rows() - 1).norm() ==
          Approx(std::abs(angle_i - angle_k) * kDeg).margin(2e-3));
  }
  // r(x) at the servo samples: Eq. 26 composes it with the nearest demo's DMP, which starts at
  // its q0; the rotation left after taking r(x) away is that DMP's rollout at equal phase.
  REQUIRE(diag.rs.rows() == diag.ts.size());
  const CartesianDmp& dmp_k = db.demo_dmp(k);
  CHECK(distance(diag.qs[0], qexp(diag.rs.row(0).transpose()) * dmp_k.q0) < 1e-12);
  RunOptions run;
  run.dt = 0.001;
  const Trajectory rollout_k = rollout(dmp_k, run);
  double worst_k = 0.0;
  int compared = 0;  // the servo samples that fall on a step of the rollout
  for (Eigen::Index j = 0; j < diag.ts.size(); ++j) {
    const Quat q_k = qexp(-diag.rs.row(j).transpose()) * diag.qs[static_cast<std::size_t>(j)];
    const double t_k = diag.ts(j) * dmp_k.tau / dmp.tau;
    const auto step = static_cast<Eigen::Index>(std::lround(t_k / run.dt));
    if (step >= rollout_k.size() || std::abs(rollout_k.ts(step) - t_k) > 1e-9) continue;
    worst_k = std::max(worst_k, distance(q_k, rollout_k.qs[static_cast<std::size_t>(step)]));
    ++compared;
  }
  CHECK(compared > 1000);
  CHECK(worst_k < 1e-9);
  // The naive method has no difference vectors.
  options.method = GeneralizeMethod::naive;
  generalize(db, q1(40.5), options, "q", -1, &diag);
  CHECK(diag.differences.empty());
  CHECK(diag.rs.rows() == 0);
}

TEST_CASE("2-D query family with positions: position within 1 mm at interior queries",
          "[generalize]") {
  const synthetic::SlerpFamily f = grid_family();
  const PreparedDatabase& db = grid_prepared();
  CHECK(db.default_bandwidth() == Approx(20.0).epsilon(1e-12));
  for (const auto model : {lwr::LocalModel::constant, lwr::LocalModel::linear}) {
    GeneralizeOptions options;
    options.local_model = model;
    for (const Eigen::Vector2d& s : {Eigen::Vector2d(15, 15), Eigen::Vector2d(25, 15),
                                     Eigen::Vector2d(15, 25), Eigen::Vector2d(20, 20)}) {
      const Errors e = evaluate(db, f, s, options);
      INFO("query " << s.transpose() << " model " << static_cast<int>(model));
      CHECK(e.position <= 1e-3);
      CHECK(e.rollout <= 1e-3);
      CHECK(e.unit <= 1e-12);
    }
  }
}

TEST_CASE("demos of different durations and sample rates generalize at equal phase",
          "[generalize]") {
  Database demos;
  synthetic::SlerpFamily f;
  for (int i = 0; i < 7; ++i) {
    synthetic::SlerpFamily fi = f;
    fi.duration = 1.5 + 0.1 * i;
    fi.rate_hz = i % 2 ? 1000.0 : 250.0;
    demos.push_back(synthetic::slerp_trajectory(fi, q1(10.0 * i), "d" + std::to_string(i)));
  }
  const PreparedDatabase db(demos, paper_prepare(), "mixed");
  GeneralizeOptions options;
  options.local_model = lwr::LocalModel::linear;
  const Eigen::VectorXd s = q1(35.0);
  const CartesianDmp dmp = generalize(db, s, options);
  CHECK(dmp.tau == Approx(1.5 + 0.35).epsilon(1e-12));  // durations are affine in the query
  RunOptions run;
  run.dt = 0.001;
  const Trajectory r = rollout(dmp, run);
  double worst = 0.0;
  for (Eigen::Index j = 0; j < r.size(); ++j) {
    worst = std::max(worst,
                     distance(r.qs[static_cast<std::size_t>(j)], truth_q(f, s, dmp.tau, r.ts(j))));
  }
  CHECK(worst <= 1e-3);
}

TEST_CASE("the sign of stored quaternions does not matter (q ~ -q)", "[generalize]") {
  const auto f = paper_family();
  Database flipped = paper_database(f);
  for (auto& q : flipped[5].qs) q.coeffs() = -q.coeffs();
  const PreparedDatabase db(flipped, paper_prepare(), "flipped");
  const auto& ref = paper_prepared();
  GeneralizeOptions options;
  const CartesianDmp a = generalize(db, q1(49.5), options);
  const CartesianDmp b = generalize(ref, q1(49.5), options);
  CHECK(distance(a.goal_o, b.goal_o) < 1e-12);
  CHECK(distance(a.q0, b.q0) < 1e-12);
  CHECK((a.weights_o - b.weights_o).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("errors say what to change", "[generalize]") {
  const auto& db = paper_prepared();
  GeneralizeOptions options;
  CHECK_THROWS_WITH(
      generalize(db, q1(500.0), options),
      Catch::Contains("no demo lies within the bandwidth") && Catch::Contains("--bandwidth"));
  CHECK_THROWS_AS(generalize(db, Eigen::Vector2d(1.0, 2.0), options), DataError);
  GeneralizeOptions narrow;
  narrow.local_model = lwr::LocalModel::linear;
  narrow.bandwidth = 3.0;  // only the demo at 36 degrees
  CHECK_THROWS_WITH(generalize(db, q1(38.0), narrow), Catch::Contains("needs at least 2 demos"));

  // Start orientations further apart than a limit given as max_spread.
  const auto f = paper_family();
  Database bad = paper_database(f);
  const Quat turn = from_rotation_vector(Eigen::Vector3d(0.0, 170.0 * kDeg, 0.0));
  for (auto& q : bad[3].qs) q = turn * q;
  const PreparedDatabase prepared(bad, paper_prepare(), "bad");
  GeneralizeOptions limited;
  limited.mean.max_spread = M_PI / 2.0;
  CHECK_THROWS_WITH(generalize(prepared, q1(31.5), limited), Catch::Contains("start orientation") &&
                                                                 Catch::Contains("demo_03") &&
                                                                 Catch::Contains("--max-spread"));

  // A spread limit outside [0, pi], whatever the demos.
  for (const double wrong : {-0.1, 3.2, std::numeric_limits<double>::quiet_NaN()}) {
    GeneralizeOptions outside;
    outside.mean.max_spread = wrong;
    CHECK_THROWS_WITH(generalize(db, q1(31.5), outside), Catch::Contains("[0, pi]"));
  }

  // Queries of different dimension, a demo without a query.
  Database mixed = paper_database(f);
  mixed[2].query = Eigen::Vector2d(1.0, 2.0);
  CHECK_THROWS_WITH(PreparedDatabase(mixed, paper_prepare(), "mixed.h5"),
                    Catch::Contains("mixed.h5") && Catch::Contains("same dimension"));
  mixed[2].query.resize(0);
  CHECK_THROWS_WITH(PreparedDatabase(mixed, paper_prepare(), "mixed.h5"),
                    Catch::Contains("has no query"));

  // A demo that cannot be fitted is named with its database.
  Database short_demo = paper_database(f);
  Trajectory& cut = short_demo[2];
  cut.ts.conservativeResize(3);
  cut.ps.conservativeResize(3, 3);
  cut.qs.resize(3);
  cut.vs->conservativeResize(3, 3);
  cut.as->conservativeResize(3, 3);
  cut.omegas_world->conservativeResize(3, 3);
  cut.domegas_world->conservativeResize(3, 3);
  CHECK_THROWS_WITH(PreparedDatabase(short_demo, paper_prepare(), "short.h5"),
                    Catch::StartsWith("short.h5: demo_02") && Catch::Contains("samples"));
}

TEST_CASE("a given start orientation is unit to the trajectories' tolerance, then normalized",
          "[generalize]") {
  const Eigen::Vector4d given(0.5, 0.5, 0.5, 0.504);  // norm 1.002: within 1e-2
  const Quat q = start_orientation_of(given, "here");
  CHECK(std::abs(q.norm() - 1.0) < 1e-15);
  CHECK(std::abs(q.w() - 0.5 / given.norm()) < 1e-15);
  CHECK(std::abs(q.z() - 0.504 / given.norm()) < 1e-15);
  CHECK_THROWS_AS(start_orientation_of(Eigen::Vector4d(1.0, 0.0, 0.0, 0.2), "x"), DataError);
  CHECK_THROWS_WITH(start_orientation_of(Eigen::Vector4d(1.0, 0.0, 0.0, 0.2), "q.csv:3"),
                    Catch::StartsWith("q.csv:3: the start orientation (1,0,0,0.2)") &&
                        Catch::Contains("not a unit quaternion"));
  CHECK_THROWS_AS(start_orientation_of(Eigen::Vector4d(1.0, 0.0, std::nan(""), 0.0), "x"),
                  DataError);
}

TEST_CASE("the naive method works end to end", "[generalize]") {
  // Unit quaternions, small errors in the interior.
  GeneralizeOptions naive;
  naive.method = GeneralizeMethod::naive;
  const Errors e = evaluate(paper_prepared(), paper_family(), q1(40.5), naive);
  CHECK(e.unit <= 1e-12);
  CHECK(e.rollout <= 1e-2);
}

TEST_CASE("table: paper simulation errors per query, model, method and bandwidth", "[.table]") {
  const auto& db = paper_prepared();
  const auto f = paper_family();
  std::printf(
      "| method | model | h/spacing | query (deg) | Eq.26 sampled | blended (re-fit data) "
      "| rollout 1 ms | max abs(norm-1) |\n|---|---|---|---|---|---|---|---|\n");
  for (const auto method : {GeneralizeMethod::paper, GeneralizeMethod::naive}) {
    for (const auto model : {lwr::LocalModel::constant, lwr::LocalModel::linear}) {
      for (const double factor : {1.5, 2.0, 3.0}) {
        GeneralizeOptions options;
        options.method = method;
        options.local_model = model;
        options.bandwidth = factor * 9.0;
        for (int i = 0; i < 10; ++i) {
          const double s = 9.0 * i + 4.5;
          const Errors e = evaluate(db, f, q1(s), options);
          std::printf("| %s | %s | %.1f | %.1f | %.3e | %.3e | %.3e | %.1e |\n",
                      method == GeneralizeMethod::paper ? "paper" : "naive",
                      model == lwr::LocalModel::constant ? "constant" : "linear", factor, s,
                      e.sampled, e.blended, e.rollout, e.unit);
        }
      }
    }
  }
}

TEST_CASE("table: 2-D family with positions", "[.table]") {
  const auto& db = grid_prepared();
  const auto f = grid_family();
  std::printf(
      "\n| model | query (deg) | Eq.26 sampled | blended | rollout 1 ms (rad) | position "
      "(mm) |\n|---|---|---|---|---|---|\n");
  for (const auto model : {lwr::LocalModel::constant, lwr::LocalModel::linear}) {
    GeneralizeOptions options;
    options.local_model = model;
    for (const double a : {5.0, 15.0, 25.0, 35.0}) {
      for (const double b : {5.0, 15.0, 25.0, 35.0}) {
        const Errors e = evaluate(db, f, Eigen::Vector2d(a, b), options);
        std::printf("| %s | %.0f,%.0f | %.3e | %.3e | %.3e | %.4f |\n",
                    model == lwr::LocalModel::constant ? "constant" : "linear", a, b, e.sampled,
                    e.blended, e.rollout, 1e3 * e.position);
      }
    }
  }
}

TEST_CASE("a demo's weight in Eq. 22 does not depend on its sample rate (duration weighting)",
          "[generalize]") {
  // Two databases that differ only in the sample rate of one demo. With duration weighting the
  // generalized movements agree far better than with the literal per-sample Eq. 22, where the
  // densely sampled demo outweighs its neighbour.
  synthetic::SlerpFamily f;
  const auto make = [&](double rate_of_demo_3) {
    Database demos;
    for (int i = 0; i < 7; ++i) {
      synthetic::SlerpFamily fi = f;
      fi.rate_hz = i == 3 ? rate_of_demo_3 : 250.0;
      demos.push_back(synthetic::slerp_trajectory(fi, q1(10.0 * i), "d" + std::to_string(i)));
    }
    return demos;
  };
  const Database sparse = make(250.0), dense = make(2000.0);
  const auto spread = [&](SampleWeighting weighting) {
    PrepareOptions p = paper_prepare();
    p.weighting = weighting;
    const PreparedDatabase a(sparse, p, "sparse"), b(dense, p, "dense");
    GeneralizeOptions options;
    options.bandwidth = 15.0;
    RunOptions run;
    const Trajectory ra = rollout(generalize(a, q1(36.0), options), run);
    const Trajectory rb = rollout(generalize(b, q1(36.0), options), run);
    REQUIRE(ra.size() == rb.size());
    double worst = 0.0;
    for (std::size_t j = 0; j < ra.qs.size(); ++j)
      worst = std::max(worst, distance(ra.qs[j], rb.qs[j]));
    return worst;
  };
  const double by_duration = spread(SampleWeighting::duration);
  const double per_sample = spread(SampleWeighting::per_sample);
  INFO("duration " << by_duration << " per sample " << per_sample);
  CHECK(by_duration < 0.1 * per_sample);
}

TEST_CASE("a database too large for its rollouts gives the same answers, integrating per query",
          "[generalize]") {
  const Database demos = paper_database(paper_family());
  PrepareOptions lean = paper_prepare();
  lean.max_dense_bytes = 0;
  const PreparedDatabase per_query(demos, lean, "lean");
  const PreparedDatabase& kept = paper_prepared();
  REQUIRE(kept.keeps_rollouts());
  REQUIRE_FALSE(per_query.keeps_rollouts());
  CHECK(per_query.median_spacing() == kept.index().median_spacing());
  for (const GeneralizeMethod method : {GeneralizeMethod::paper, GeneralizeMethod::naive}) {
    GeneralizeOptions options;
    options.method = method;
    for (const Eigen::Index exclude : {Eigen::Index{-1}, Eigen::Index{4}}) {
      const CartesianDmp a = generalize(kept, q1(40.5), options, "q", exclude);
      const CartesianDmp b = generalize(per_query, q1(40.5), options, "q", exclude);
      CHECK(a.weights_o == b.weights_o);
      CHECK(a.weights_p == b.weights_p);
      CHECK(a.goal_o.coeffs() == b.goal_o.coeffs());
    }
  }
}

TEST_CASE("the re-fit is fit()'s least squares on the blended samples and a stretch at rest",
          "[generalize]") {
  // The reference, from the library's batch functions: the blended samples followed by half as
  // many at rest at the goal, derivatives by angular_derivatives, targets of Eq. 1, weights by
  // solve_weights. The generalized DMP must move as the one with those weights does.
  for (const double query : {40.5, 13.5}) {
    GeneralizeDiagnostics diag;
    const CartesianDmp dmp = generalize(paper_prepared(), q1(query), {}, "q", -1, &diag);
    const Eigen::Index steps = diag.ts.size() - 1;
    const Eigen::Index rest = (steps + 1) / 2;
    const double dt = dmp.tau / static_cast<double>(steps);
    Trajectory target;
    target.ts.resize(steps + 1 + rest);
    target.ts << diag.ts,
        Eigen::VectorXd::LinSpaced(rest, dmp.tau + dt, dmp.tau + static_cast<double>(rest) * dt);
    target.qs = diag.qs_blended;
    target.qs.resize(static_cast<std::size_t>(target.ts.size()), diag.qs_blended.back());
    const AngularDerivatives der = angular_derivatives(target.ts, target.qs);
    target.omegas_world = der.omegas_world;
    target.domegas_world = der.domegas_world;
    CartesianDmp reference = dmp;
    reference.weights_o =
        solve_weights(sample_phases(target.ts, dmp.tau, dmp.constants.alpha_x),
                      orientation_forcing_targets(target, dmp.tau, dmp.goal_o, dmp.constants),
                      Eigen::VectorXd::Ones(target.ts.size()), dmp.basis, 0.0);
    RunOptions run;
    run.dt = 0.001;
    const Trajectory a = rollout(dmp, run), b = rollout(reference, run);
    REQUIRE(a.size() == b.size());
    double worst = 0.0;
    for (std::size_t j = 0; j < a.qs.size(); ++j)
      worst = std::max(worst, distance(a.qs[j], b.qs[j]));
    INFO("query " << query);
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("start adaptation: the offset from the generalized start fades out over the movement",
          "[generalize]") {
  const auto& db = grid_prepared();
  const Eigen::Vector2d s(15.0, 25.0);
  GeneralizeOptions plain;
  const CartesianDmp base = generalize(db, s, plain);
  const Eigen::Vector3d dp(0.03, -0.02, 0.015);                           // m
  const Quat dq = from_rotation_vector(Eigen::Vector3d(0.2, -0.1, 0.3));  // 0.37 rad
  GeneralizeOptions adapted = plain;
  adapted.start_position = base.p0 + dp;
  adapted.start_orientation = dq * base.q0;
  adapted.start_fade = 0.6;
  const CartesianDmp moved = generalize(db, s, adapted);
  CHECK((moved.p0 - *adapted.start_position).norm() < 1e-15);
  CHECK(distance(moved.q0, *adapted.start_orientation) < 1e-12);
  // The start velocity, the goal and the duration stay the generalized ones.
  CHECK((moved.v0 - base.v0).norm() < 1e-15);
  CHECK((moved.goal_p - base.goal_p).norm() < 1e-15);
  CHECK(distance(moved.goal_o, base.goal_o) < 1e-15);
  CHECK(moved.tau == base.tau);
  RunOptions run;
  run.dt = 0.001;
  const Trajectory a = rollout(base, run), b = rollout(moved, run);
  REQUIRE(a.size() == b.size());
  const Eigen::Vector3d e = log_difference(*adapted.start_orientation, base.q0);  // half angle
  double worst_p = 0.0, worst_q = 0.0;
  for (Eigen::Index j = 0; j < a.size(); ++j) {
    // The weight written out here: 1 - s(t / (0.6 tau)), s the minimum-jerk polynomial.
    const double w = 1.0 - mj(a.ts(j) / (0.6 * base.tau));
    const auto ju = static_cast<std::size_t>(j);
    worst_p = std::max(worst_p, (b.ps.row(j) - a.ps.row(j) - w * dp.transpose()).norm());
    worst_q = std::max(worst_q, distance(b.qs[ju], qexp(w * e) * a.qs[ju]));
  }
  // Within the re-fits' errors (the offset is 3.9 cm and 0.37 rad).
  CHECK(worst_p < 5e-4);
  CHECK(worst_q < 5e-3);
  CHECK((b.ps.row(0).transpose() - *adapted.start_position).norm() < 1e-12);
  CHECK(distance(b.qs.front(), *adapted.start_orientation) < 1e-12);
  CHECK((b.ps.row(b.size() - 1) - a.ps.row(a.size() - 1)).norm() < 1e-4);
  CHECK(distance(b.qs.back(), a.qs.back()) < 1e-4);
  // Bad fades are usage errors.
  GeneralizeOptions bad = adapted;
  bad.start_fade = 0.0;
  CHECK_THROWS_AS(generalize(db, s, bad), UsageError);
}

TEST_CASE("gpr: the Gaussian process over all demos generalizes the paper simulation",
          "[generalize]") {
  const auto& db = paper_prepared();
  const auto f = paper_family();
  GeneralizeOptions options;
  options.local_model = lwr::LocalModel::gpr;
  for (const double s : {4.5, 31.5, 58.5, 85.5}) {
    const Errors e = evaluate(db, f, q1(s), options);
    INFO("query " << s);
    CHECK(e.rollout <= 1e-3);
    CHECK(e.unit <= 1e-12);
  }
  GeneralizeDiagnostics at_demo, far;
  generalize(db, q1(36.0), options, "q", -1, &at_demo);
  generalize(db, q1(180.0), options, "q", -1, &far);
  // Every demo is a neighbour; the goal's predictive std is there, small among the demos and
  // larger far outside them.
  CHECK(at_demo.neighbours.size() == 11);
  CHECK(at_demo.coefficients.sum() == Approx(1.0).epsilon(1e-12));
  REQUIRE(at_demo.goal_std_orientation_rad);
  REQUIRE(far.goal_std_orientation_rad);
  CHECK(*at_demo.goal_std_orientation_rad < 0.01);
  CHECK(*far.goal_std_orientation_rad > 3.0 * *at_demo.goal_std_orientation_rad);
  // The kernel-weighted models have none.
  GeneralizeDiagnostics constant;
  generalize(db, q1(40.5), GeneralizeOptions{}, "q", -1, &constant);
  CHECK_FALSE(constant.goal_std_orientation_rad);
}

// --- time alignment (PrepareOptions::align = dtw) ---------------------------------------------

namespace {

// One shape re-timed by known warps: the analytic movement (cdmp::test) along the minimum-jerk
// path sigma(u) = 2 mj(u), u in [0, 1], recorded at the times 2 w_s(u) s of the warp
// w_s(u) = u + a(s) sin(pi u) / pi, a(s) = 0.3 s (w_s' = 1 + a cos(pi u) in [0.7, 1.3]): the
// pose of aligned share u is reached at share w_s(u) of the 2 s. Written out here, not taken
// from the code under test.
double warp_truth(double s, double u) { return u + 0.3 * s * std::sin(M_PI * u) / M_PI; }

Trajectory retimed_shape(double s, Eigen::Index count) {
  const Eigen::VectorXd us = Eigen::VectorXd::LinSpaced(count, 0.0, 1.0);
  Trajectory t = test::analytic_movement(us.unaryExpr([](double u) { return 2.0 * mj(u); }));
  for (Eigen::Index j = 0; j < count; ++j) t.ts(j) = 2.0 * warp_truth(s, us(j));
  t.vs.reset();
  t.as.reset();
  t.omegas_world.reset();
  t.domegas_world.reset();
  t.query = Eigen::VectorXd::Constant(1, s);
  return t;
}

Database retimed_family() {
  Database db;
  for (const double s : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    db.push_back(retimed_shape(s, 201));
    db.back().name = "s" + std::to_string(db.size());
  }
  return db;
}

PreparedDatabase prepared_family(TimeAlignment align) {
  PrepareOptions p;
  p.fit.n_basis = 40;
  p.align = align;
  return PreparedDatabase(retimed_family(), p, "retimed");
}

// The generalized movement at query s run at 1 ms against the truth (the shape re-timed by
// w_s), max errors: timed (on the truth's stamps) and shape only (aligned by DTW).
std::pair<Comparison, Comparison> retimed_errors(const PreparedDatabase& db, double s) {
  GeneralizeOptions options;
  const CartesianDmp dmp = generalize(db, Eigen::VectorXd::Constant(1, s), options);
  RunOptions run;
  run.dt = 0.001;
  const Trajectory rolled = rollout(dmp, run);
  const Trajectory truth = retimed_shape(s, 401);
  CompareOptions shape;
  shape.align = DtwOptions{};
  return {compare_trajectories(truth, rolled), compare_trajectories(truth, rolled, shape)};
}

}  // namespace

TEST_CASE("alignment: the demos' warps to the central demo are recovered",
          "[generalize][alignment]") {
  const PreparedDatabase db = prepared_family(TimeAlignment::dtw);
  REQUIRE(db.reference() == 2);  // s = 0, the mean of the queries
  for (Eigen::Index i = 0; i < db.size(); ++i) {
    const Eigen::VectorXd& w = db.demo(i).warp;
    REQUIRE(w.size() == PreparedDatabase::kWarpSamples);
    CHECK(w(0) == 0.0);
    CHECK(w(w.size() - 1) == 1.0);
    double worst = 0.0;
    for (Eigen::Index k = 0; k < w.size(); ++k) {
      const double u = static_cast<double>(k) / static_cast<double>(w.size() - 1);
      worst = std::max(worst, std::abs(w(k) - warp_truth(db.queries()(0, i), u)));
      if (k > 0) CHECK(w(k) >= w(k - 1));
    }
    INFO("demo " << i << ": largest warp error " << worst);
    CHECK(worst < 0.01);  // 1 % of the duration, 2 of the 201 samples
  }
  CHECK(prepared_family(TimeAlignment::none).reference() == -1);
  CHECK(prepared_family(TimeAlignment::none).demo(0).warp.size() == 0);
}

TEST_CASE("alignment: the generalized movement has the shape and the interpolated timing",
          "[generalize][alignment]") {
  // At s = 0.25 the kernel's demos (-0.5 .. 1) lie symmetric about the query, so the weighted
  // mean of their warps is w_0.25 exactly; the shape is the same in every demo.
  const auto [timed_dtw, shape_dtw] = retimed_errors(prepared_family(TimeAlignment::dtw), 0.25);
  const auto [timed_none, shape_none] = retimed_errors(prepared_family(TimeAlignment::none), 0.25);
  INFO("timed max: dtw " << timed_dtw.orientation.max << " rad " << timed_dtw.position.max
                         << " m, none " << timed_none.orientation.max << " rad "
                         << timed_none.position.max << " m");
  INFO("shape max: dtw " << shape_dtw.orientation.max << " rad, none " << shape_none.orientation.max
                         << " rad");
  // Measured: dtw 5.4e-4 rad and 1.9 mm, none 1.4e-2 rad and 35 mm.
  CHECK(timed_dtw.orientation.max < 2e-3);
  CHECK(timed_dtw.position.max < 5e-3);
  CHECK(timed_dtw.orientation.max < 0.3 * timed_none.orientation.max);
  CHECK(timed_dtw.position.max < 0.3 * timed_none.position.max);
  // Shape only, both are near the floor of the matching's resolution (6e-3 rad and 7e-3 rad).
  CHECK(shape_dtw.orientation.max < shape_none.orientation.max);
}

TEST_CASE("alignment: a re-timed generalization stays at its goal after tau",
          "[generalize][alignment]") {
  // The valve stand-in of experiments/real-data (its eight angles, seed and 200 Hz) without the
  // demo at 19 degrees, generalized there: the pooled position DMP strays about 1 cm after tau,
  // and its re-fit for the re-timing turned that into 1.7 cm here, 0.3 m on the experiment's
  // database (bring_position_to_rest).
  synthetic::ValveFamily family;
  family.rate_hz = 200.0;
  synthetic::ValveSpec spec;
  spec.angles = {-45.0, -32.0, -19.0, -6.0, 6.0, 32.0, 45.0};
  PrepareOptions p;
  p.align = TimeAlignment::dtw;
  const PreparedDatabase db(synthetic::valve_database(family, spec), p, "valve");
  const CartesianDmp dmp = generalize(db, Eigen::VectorXd::Constant(1, 19.0), GeneralizeOptions{});
  RunOptions run;
  run.dt = 0.001;
  run.end_time = 1.6 * dmp.tau;
  const Trajectory r = rollout(dmp, run);
  double worst = 0.0;
  for (Eigen::Index j = 0; j < r.size(); ++j) {
    if (r.ts(j) >= dmp.tau) worst = std::max(worst, (r.ps.row(j).transpose() - dmp.goal_p).norm());
  }
  INFO("largest distance from the goal position after tau: " << worst << " m");
  CHECK(worst < 2e-3);
}

namespace {

// Demo by demo and field by field, whether two preparations hold exactly the same numbers.
void check_same_preparation(const PreparedDatabase& a, const PreparedDatabase& b) {
  REQUIRE(a.size() == b.size());
  CHECK(a.options().fit.n_basis == b.options().fit.n_basis);
  CHECK(a.keeps_rollouts() == b.keeps_rollouts());
  CHECK(a.queries() == b.queries());
  CHECK(a.median_spacing() == b.median_spacing());
  CHECK(a.reference() == b.reference());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const PreparedDatabase::Demo& x = a.demo(i);
    const PreparedDatabase::Demo& y = b.demo(i);
    CHECK(x.dmp.name == y.dmp.name);
    CHECK(x.warp == y.warp);
    CHECK(x.dmp.weights_p == y.dmp.weights_p);
    CHECK(x.dmp.weights_o == y.dmp.weights_o);
    CHECK(x.ts == y.ts);
    CHECK(x.xs == y.xs);
    CHECK(x.sample_w == y.sample_w);
    CHECK(x.rhs_p == y.rhs_p);
    REQUIRE(x.qs.size() == y.qs.size());
    for (std::size_t j = 0; j < x.qs.size(); ++j) CHECK(x.qs[j].coeffs() == y.qs[j].coeffs());
    CHECK(x.rollout.ts == y.rollout.ts);
    CHECK(x.rollout.qs.size() == y.rollout.qs.size());
  }
}

}  // namespace

TEST_CASE("a database prepared as it streams is the one prepared from the held demos",
          "[generalize][streaming]") {
  const Database db = paper_database(paper_family());
  int reads = 0;
  const PreparedDatabase::DemoSource source = [&](const PreparedDatabase::DemoVisitor& visit) {
    ++reads;
    for (const Trajectory& demo : db) visit(demo);
  };
  SECTION("N given: one read") {
    const PreparedDatabase streamed(source, paper_prepare(), "paper");
    CHECK(reads == 1);
    check_same_preparation(streamed, PreparedDatabase(db, paper_prepare(), "paper"));
    CHECK(streamed.keeps_rollouts());
  }
  SECTION("a basis search: two reads, the largest N of all demos") {
    PrepareOptions p = paper_prepare();
    p.fit.basis_search = BasisSearch{};
    p.fit.basis_search->smallest = 10;
    const PreparedDatabase streamed(source, p, "paper");
    CHECK(reads == 2);
    const PreparedDatabase held(db, p, "paper");
    check_same_preparation(streamed, held);
    int largest = 0;
    for (const Trajectory& demo : db) largest = std::max(largest, choose_basis(demo, p.fit));
    CHECK(streamed.options().fit.n_basis == largest);
  }
  SECTION("aligned by DTW: three reads, four with a basis search, the held preparation") {
    const Database valve =
        synthetic::valve_database(synthetic::ValveFamily{}, synthetic::ValveSpec{});
    const PreparedDatabase::DemoSource valves = [&](const PreparedDatabase::DemoVisitor& visit) {
      ++reads;
      for (const Trajectory& demo : valve) visit(demo);
    };
    PrepareOptions p;
    p.align = TimeAlignment::dtw;
    const PreparedDatabase streamed(valves, p, "valve");
    CHECK(reads == 3);
    const PreparedDatabase held(valve, p, "valve");
    CHECK(held.reference() >= 0);
    REQUIRE(held.demo(0).warp.size() == PreparedDatabase::kWarpSamples);
    check_same_preparation(streamed, held);
    p.fit.basis_search = BasisSearch{};
    reads = 0;
    const PreparedDatabase searched(valves, p, "valve");
    CHECK(reads == 4);
    check_same_preparation(searched, PreparedDatabase(valve, p, "valve"));
  }
  SECTION("rollouts beyond max_dense_bytes: none kept, the same answers") {
    PrepareOptions p = paper_prepare();
    p.max_dense_bytes = 1000;
    const PreparedDatabase streamed(source, p, "paper");
    CHECK_FALSE(streamed.keeps_rollouts());
    check_same_preparation(streamed, PreparedDatabase(db, p, "paper"));
    const CartesianDmp a = generalize(streamed, q1(31.5), GeneralizeOptions{});
    const CartesianDmp b = generalize(paper_prepared(), q1(31.5), GeneralizeOptions{});
    CHECK(a.weights_o == b.weights_o);
    CHECK(a.weights_p == b.weights_p);
  }
}

TEST_CASE("a streamed preparation refuses a source that changes or holds nothing",
          "[generalize][streaming]") {
  const Database db = paper_database(paper_family());
  PrepareOptions p = paper_prepare();
  p.fit.basis_search = BasisSearch{};
  int reads = 0;
  std::size_t second_count = db.size() - 1;  // the second read: one demo fewer
  const PreparedDatabase::DemoSource shrinking = [&](const PreparedDatabase::DemoVisitor& visit) {
    const std::size_t n = reads++ == 0 ? db.size() : second_count;
    for (std::size_t i = 0; i < n; ++i) visit(db[i]);
  };
  CHECK_THROWS_WITH(PreparedDatabase(shrinking, p, "db.h5"),
                    Catch::StartsWith("db.h5: the demonstrations changed between the two reads") &&
                        Catch::Contains("11 demos at first"));
  reads = 0;
  second_count = db.size() + 1;  // one more (the first again)
  const PreparedDatabase::DemoSource growing = [&](const PreparedDatabase::DemoVisitor& visit) {
    const std::size_t n = reads++ == 0 ? db.size() : second_count;
    for (std::size_t i = 0; i < n; ++i) visit(db[i % db.size()]);
  };
  CHECK_THROWS_WITH(PreparedDatabase(growing, p, "db.h5"), Catch::Contains("changed between"));
  // Aligned: every read after the first is checked against it.
  PrepareOptions aligned = paper_prepare();
  aligned.align = TimeAlignment::dtw;
  for (const std::size_t count : {db.size() - 1, db.size() + 1}) {
    reads = 0;
    second_count = count;
    CHECK_THROWS_WITH(PreparedDatabase(growing, aligned, "db.h5"),
                      Catch::StartsWith("db.h5: the demonstrations changed between the two reads"));
  }
  CHECK_THROWS_WITH(PreparedDatabase([](const PreparedDatabase::DemoVisitor&) {}, aligned, "e.h5"),
                    Catch::Equals("e.h5: the database holds no demonstrations"));
  const PreparedDatabase::DemoSource nothing = [](const PreparedDatabase::DemoVisitor&) {};
  CHECK_THROWS_WITH(PreparedDatabase(nothing, p, "empty.h5"),
                    Catch::Equals("empty.h5: the database holds no demonstrations"));
  CHECK_THROWS_WITH(PreparedDatabase(nothing, paper_prepare(), "empty.h5"),
                    Catch::Equals("empty.h5: the database holds no demonstrations"));
  // A demo without a query far into the source: named, after the ones before it.
  Database mixed = db;
  mixed[9].query.resize(0);
  const PreparedDatabase::DemoSource faulty = [&](const PreparedDatabase::DemoVisitor& visit) {
    for (const Trajectory& demo : mixed) visit(demo);
  };
  CHECK_THROWS_WITH(PreparedDatabase(faulty, paper_prepare(), "mixed.h5"),
                    Catch::StartsWith("mixed.h5: demo") && Catch::Contains("has no query"));
}
