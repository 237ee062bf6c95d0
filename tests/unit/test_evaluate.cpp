// Tests of cdmp/evaluate.hpp on the paper's simulation (11 demos, 0..90 degrees): leave-one-out
// reports every demo, small errors inside, the nearest-demo baseline beside them; the bandwidth
// choice picks the candidate of least RMS error among those at which every demo generalizes, and
// refuses when none does.
#include <catch2/catch.hpp>
#include <cmath>

#include "cdmp/error.hpp"
#include "cdmp/evaluate.hpp"
#include "cdmp/synthetic.hpp"

using namespace cdmp;

namespace {

const Database& paper_demos() {
  static const Database db = synthetic::slerp_database(synthetic::SlerpFamily{}, {});
  return db;
}

const PreparedDatabase& paper_prepared() {
  static const PreparedDatabase db = [] {
    PrepareOptions p;
    p.fit.n_basis = 30;
    return PreparedDatabase(paper_demos(), p, "paper");
  }();
  return db;
}

double rms_max_orientation(const std::vector<LeaveOneOutResult>& results) {
  double sum2 = 0.0;
  for (const auto& r : results) sum2 += r.max_orientation_rad * r.max_orientation_rad;
  return std::sqrt(sum2 / static_cast<double>(results.size()));
}

bool all_ok(const std::vector<LeaveOneOutResult>& results) {
  for (const auto& r : results) {
    if (!r.ok) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("leave-one-out reports every demo", "[evaluate]") {
  GeneralizeOptions options;
  options.bandwidth = 27.0;
  options.local_model = lwr::LocalModel::linear;
  const auto results = leave_one_out(paper_prepared(), paper_demos(), options);
  REQUIRE(results.size() == 11);
  for (std::size_t i = 0; i < results.size(); ++i) {
    INFO(results[i].name << " " << results[i].error);
    CHECK(results[i].name == paper_demos()[i].name);
    // The baseline: the nearest other demo is 9 degrees away, its recording about that far off
    // at the end (rad), far more than the generalization.
    CHECK(results[i].nearest_max_orientation_rad == Approx(9.0 * M_PI / 180.0).margin(1e-3));
    if (i == 0 || i + 1 == results.size()) continue;
    CHECK(results[i].ok);
    // Leaving a demo out doubles the spacing around it; the error stays small.
    CHECK(results[i].max_orientation_rad < 2e-3);
  }
  // The database must be the one prepared.
  const Database fewer(paper_demos().begin(), paper_demos().begin() + 3);
  CHECK_THROWS_AS(leave_one_out(paper_prepared(), fewer, options), UsageError);
}

TEST_CASE("the bandwidth chosen is the candidate of least leave-one-out error", "[evaluate]") {
  GeneralizeOptions options;
  options.local_model = lwr::LocalModel::linear;
  const std::vector<double> factors = {1.25, 2.0, 3.0};
  const double spacing = paper_prepared().median_spacing();
  const double chosen = choose_bandwidth(paper_prepared(), paper_demos(), options, factors);
  double best = -1.0, best_rms = 0.0;
  for (const double factor : factors) {
    GeneralizeOptions trial = options;
    trial.bandwidth = factor * spacing;
    const auto results = leave_one_out(paper_prepared(), paper_demos(), trial);
    // At 1.25 spacings an end demo left out has a single neighbour: no affine fit.
    if (factor == 1.25) CHECK_FALSE(all_ok(results));
    if (!all_ok(results)) continue;
    const double rms = rms_max_orientation(results);
    if (best < 0.0 || rms < best_rms) {
      best = trial.bandwidth;
      best_rms = rms;
    }
  }
  REQUIRE(best > 0.0);
  CHECK(chosen == best);
  CHECK_THROWS_AS(choose_bandwidth(paper_prepared(), paper_demos(), options, {1.25}), DataError);
}

TEST_CASE("leave-one-out and the bandwidth choice work on start orientations 1.6-2.2 rad apart",
          "[evaluate]") {
  // Every other demo turned as a whole by 1.6 to 2.2 rad about y: neighbours' start and goal
  // orientations then lie further apart than the former fixed limit of pi/2.
  Database turned = paper_demos();
  for (std::size_t i = 1; i < turned.size(); i += 2) {
    const double angle = 1.6 + 0.6 * static_cast<double>(i - 1) / 8.0;
    const Quat turn = from_rotation_vector(Eigen::Vector3d(0.0, angle, 0.0));
    for (Quat& q : turned[i].qs) q = turn * q;
  }
  PrepareOptions p;
  p.fit.n_basis = 30;
  const PreparedDatabase prepared(turned, p, "turned");
  GeneralizeOptions options;
  options.bandwidth = 27.0;  // 3 spacings: a demo left out sees both groups
  GeneralizeDiagnostics diagnostics;
  generalize(prepared, Eigen::VectorXd::Constant(1, 40.0), options, "q", -1, &diagnostics);
  CHECK(diagnostics.orientation_spread > 1.6);
  CHECK(diagnostics.orientation_spread < 2.7);  // the goals differ by the query angles too
  const auto results = leave_one_out(prepared, turned, options);
  for (const auto& r : results) {
    INFO(r.name << " " << r.error);
    CHECK(r.ok);
  }
  CHECK(choose_bandwidth(prepared, turned, GeneralizeOptions{}) > 0.0);
  // A limit restores the refusal.
  GeneralizeOptions limited = options;
  limited.mean.max_spread = M_PI / 2.0;
  CHECK_THROWS_AS(generalize(prepared, Eigen::VectorXd::Constant(1, 40.0), limited), DataError);
  const auto refused = leave_one_out(prepared, turned, limited);
  CHECK_FALSE(all_ok(refused));
  CHECK(refused[5].error.find("--max-spread") != std::string::npos);
}

TEST_CASE("leave-one-out's shape-only errors: none without DTW options, at most the timed ones",
          "[evaluate][alignment]") {
  GeneralizeOptions options;
  options.bandwidth = 27.0;
  const auto plain = leave_one_out(paper_prepared(), paper_demos(), options);
  CHECK(std::isnan(plain[5].shape.rms_orientation_rad));
  CHECK(std::isnan(plain[5].nearest_shape.rms_orientation_rad));
  const auto results = leave_one_out(paper_prepared(), paper_demos(), options,
                                     LooStart::generalized, Integrator::euler, DtwOptions{});
  REQUIRE(results.size() == 11);
  for (std::size_t i = 1; i + 1 < results.size(); ++i) {
    const LeaveOneOutResult& r = results[i];
    INFO(r.name);
    REQUIRE(r.ok);
    // The timed errors are those without DTW options.
    CHECK(r.timed.rms_orientation_rad == plain[i].timed.rms_orientation_rad);
    // The slerp family's demos share one timing: aligned, the generalization is about as close
    // as timed, up to the resolution of the matching (a few 1e-4 rad); the nearest demo (9
    // degrees away in its rotation) is not brought closer by any re-timing of its shape, which
    // reaches a different goal.
    CHECK(r.shape.rms_orientation_rad <= 1.1 * r.timed.rms_orientation_rad + 5e-4);
    CHECK(r.nearest_shape.max_orientation_rad > 0.1);
    CHECK(std::isfinite(r.kernel_mean_shape.rms_position_m));
    CHECK(std::isfinite(r.mean_shape.rms_orientation_rad));
  }
}

namespace {

// A turn by `angle` rad about z and a move by `length` m along x, both at a constant rate over
// `duration` s, sampled at 201 stamps, at the 1-D query s.
Trajectory even_turn(const std::string& name, double s, double duration, double angle,
                     double length) {
  Trajectory t;
  t.name = name;
  t.query = Eigen::VectorXd::Constant(1, s);
  const Eigen::Index n = 201;
  t.ts = Eigen::VectorXd::LinSpaced(n, 0.0, duration);
  t.ps = MatrixX3::Zero(n, 3);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double u = static_cast<double>(j) / static_cast<double>(n - 1);
    t.ps(j, 0) = length * u;
    t.qs.push_back(from_rotation_vector(Eigen::Vector3d(0.0, 0.0, angle * u)));
  }
  return t;
}

}  // namespace

TEST_CASE("leave-one-out's own-path reference costs the duration the others predict, no more",
          "[evaluate]") {
  // Three demos of one path at queries -1, 0, 1; the middle one left out sees the other two at
  // equal distances, so their kernel weights are equal and the duration they predict is the mean
  // of theirs, 1.4 s. Its own path re-timed to 1.4 s lags behind it by angle * t * (1/T - 1/1.4)
  // at each of its stamps t <= T: the most at its end, angle * (1 - T / 1.4), and as much in
  // position.
  const double angle = 1.0, length = 0.2;
  for (const double own : {1.0, 1.4}) {
    const Database db = {even_turn("a", -1.0, 1.2, angle, length),
                         even_turn("b", 0.0, own, angle, length),
                         even_turn("c", 1.0, 1.6, angle, length)};
    PrepareOptions p;
    p.fit.n_basis = 10;
    const PreparedDatabase prepared(db, p, "turns");
    GeneralizeOptions options;
    options.bandwidth = 2.0;
    const auto results = leave_one_out(prepared, db, options, LooStart::generalized,
                                       Integrator::euler, DtwOptions{});
    const LeaveOneOutResult& r = results[1];
    INFO("own duration " << own);
    const double lag = 1.0 - own / 1.4;
    CHECK(r.own_path_timed.max_orientation_rad == Approx(angle * lag).margin(1e-9));
    CHECK(r.own_path_timed.max_position_m == Approx(length * lag).margin(1e-9));
    double sum2 = 0.0;
    for (Eigen::Index j = 0; j < db[1].size(); ++j) {
      const double e = angle * db[1].ts(j) * (1.0 / own - 1.0 / 1.4);
      sum2 += e * e;
    }
    CHECK(r.own_path_timed.rms_orientation_rad ==
          Approx(std::sqrt(sum2 / static_cast<double>(db[1].size()))).margin(1e-9));
    // Shape only it is the demo itself.
    CHECK(r.own_path_shape.max_orientation_rad < 1e-9);
    CHECK(r.own_path_shape.max_position_m < 1e-9);
  }
}
