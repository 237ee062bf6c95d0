// Issue 14's defaults: the smoothing chosen from the data (--smooth auto), no motion invented at
// the ends, the basis chosen per demo (--basis auto) with a banded solve, the exact time stamps of
// rollout() and what a fit records; the accuracy targets on synthetic data with exact truths.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "cdmp/fit.hpp"
#include "cdmp/min_jerk.hpp"
#include "cdmp/rollout.hpp"
#include "cdmp/smoothing.hpp"
#include "cdmp/synthetic.hpp"
#include "dmp_test_support.hpp"

using cdmp::MatrixX3;
using cdmp::Quat;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The demo: 2 s, 90 degrees about a tilted axis, 0.3 m, rest to rest, at rate_hz, with
// no derivative columns (so that they are estimated, as for a recording).
cdmp::Trajectory slerp_demo(double rate_hz) {
  cdmp::synthetic::SlerpFamily family;
  family.axis = Eigen::Vector3d(1.0, 2.0, 2.0);
  family.start = cdmp::quat_wxyz(0.8, 0.2, -0.4, 0.4);
  family.duration = 2.0;
  family.rate_hz = rate_hz;
  family.p_start = Eigen::Vector3d(0.4, -0.1, 0.3);
  family.translation = Eigen::Vector3d(0.1, 0.2, -0.2);
  cdmp::Trajectory demo =
      cdmp::synthetic::slerp_trajectory(family, Eigen::VectorXd::Constant(1, 90.0), "demo");
  demo.vs.reset();
  demo.as.reset();
  demo.omegas_world.reset();
  demo.domegas_world.reset();
  return demo;
}

// White noise of the given standard deviation per axis (orientation: a random rotation vector
// multiplied on the left), from a fixed seed.
cdmp::Trajectory with_noise(cdmp::Trajectory demo, double rad, double m, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index j = 0; j < demo.size(); ++j) {
    for (int c = 0; c < 3; ++c) demo.ps(j, c) += m * normal(engine);
    const Eigen::Vector3d r(normal(engine), normal(engine), normal(engine));
    Quat& q = demo.qs[static_cast<std::size_t>(j)];
    q = cdmp::qmul(cdmp::from_rotation_vector(rad * r), q);
  }
  return demo;
}

// The options of the tools' defaults: --smooth auto, --basis auto.
cdmp::FitOptions tool_defaults() {
  cdmp::FitOptions options;
  options.smoothing.automatic = true;
  options.basis_search = cdmp::BasisSearch{};
  return options;
}

struct Errors {
  double max_rad = 0.0, rms_rad = 0.0, max_m = 0.0, rms_m = 0.0;
};

// The DMP run with RK4 at 1 ms against the truth, compared at the truth's samples (the run's
// time stamps are k * 1 ms exactly, so a truth at 1 kHz or 100 Hz falls on them).
Errors against_truth(const cdmp::CartesianDmp& dmp, const cdmp::Trajectory& truth) {
  cdmp::RunOptions run;
  run.dt = 0.001;
  run.integrator = cdmp::Integrator::rk4;
  const cdmp::Trajectory out = cdmp::rollout(dmp, run);
  Errors e;
  for (Eigen::Index j = 0; j < truth.size(); ++j) {
    const auto k = static_cast<Eigen::Index>(std::lround((truth.ts(j) - truth.ts(0)) / run.dt));
    REQUIRE(k < out.size());
    REQUIRE(std::abs(out.ts(k) - (truth.ts(j) - truth.ts(0))) < 1e-12);
    const double o =
        cdmp::distance(out.qs[static_cast<std::size_t>(k)], truth.qs[static_cast<std::size_t>(j)]);
    const double p = (out.ps.row(k) - truth.ps.row(j)).norm();
    e.max_rad = std::max(e.max_rad, o);
    e.max_m = std::max(e.max_m, p);
    e.rms_rad += o * o;
    e.rms_m += p * p;
  }
  e.rms_rad = std::sqrt(e.rms_rad / static_cast<double>(truth.size()));
  e.rms_m = std::sqrt(e.rms_m / static_cast<double>(truth.size()));
  return e;
}

// Ten out-and-back strokes of different amplitude, 3 s each, 30 s at 100 Hz: each half a
// minimum-jerk movement, 10 cm and 30 degrees at amplitude 1.
cdmp::Trajectory strokes(double rate = 100.0) {
  const double period = 3.0;
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 2.0).normalized();
  const Quat start = cdmp::quat_wxyz(0.8, 0.2, -0.4, 0.4);
  cdmp::Trajectory demo;
  demo.name = "strokes";
  const Eigen::Index count = static_cast<Eigen::Index>(10 * period * rate) + 1;
  demo.ts = Eigen::VectorXd::LinSpaced(count, 0.0, 10 * period);
  demo.ps.resize(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const double t = demo.ts(j);
    const int k = std::min(9, static_cast<int>(t / period));
    const double amplitude = 0.4 + 0.6 * ((7 * k) % 10) / 9.0;
    const double u = (t - k * period) / period;
    const double shape = cdmp::min_jerk(u <= 0.5 ? 2.0 * u : 2.0 - 2.0 * u);
    demo.ps.row(j) << 0.4 + 0.1 * amplitude * shape, -0.1 + 0.02 * amplitude * shape, 0.3;
    demo.qs.push_back(
        cdmp::qmul(cdmp::from_rotation_vector(30.0 * kDeg * amplitude * shape * axis), start));
  }
  return demo;
}

}  // namespace

TEST_CASE("noise_level estimates white noise and sees none in a clean movement", "[defaults]") {
  const cdmp::Trajectory clean = slerp_demo(100.0);
  CHECK(cdmp::noise_level(clean.ts, clean.ps) < 1e-7);
  CHECK(cdmp::noise_level(clean.ts, clean.qs) < 1e-6);
  const cdmp::Trajectory noisy = with_noise(clean, 0.5 * kDeg, 0.5e-3, 1);
  CHECK(cdmp::noise_level(noisy.ts, noisy.ps) == Approx(0.5e-3).epsilon(0.1));
  CHECK(cdmp::noise_level(noisy.ts, noisy.qs) == Approx(0.5 * kDeg).epsilon(0.1));
  // On jittered time stamps the stencils follow the grid: still no noise in a smooth movement.
  const cdmp::Trajectory jittered =
      cdmp::test::analytic_movement(cdmp::test::jittered_grid(0.0, 2.0, 400));
  CHECK(cdmp::noise_level(jittered.ts, jittered.ps) < 1e-6);
}

TEST_CASE("smoothing auto: (almost) none for clean data, a bandwidth for noisy data",
          "[defaults]") {
  cdmp::SmoothingOptions automatic;
  automatic.automatic = true;
  const cdmp::Trajectory clean = slerp_demo(1000.0);
  const cdmp::SmoothingChoice none =
      cdmp::choose_smoothing(clean.ts, clean.ps, clean.qs, automatic);
  INFO("clean: sigma " << none.position_s << " s, " << none.orientation_s << " s");
  CHECK(none.position_s <= 0.002);  // at most a window of 6 samples: no change worth the name
  CHECK(none.orientation_s <= 0.002);
  const cdmp::Trajectory noisy = with_noise(slerp_demo(100.0), 0.5 * kDeg, 0.5e-3, 2);
  const cdmp::SmoothingChoice some =
      cdmp::choose_smoothing(noisy.ts, noisy.ps, noisy.qs, automatic);
  INFO("noisy: sigma " << some.position_s << " s, " << some.orientation_s << " s");
  CHECK(some.position_s >= 0.03);
  CHECK(some.orientation_s >= 0.03);
  CHECK(some.position_rest[0]);
  CHECK(some.position_rest[1]);
  CHECK(some.orientation_rest[0]);
  CHECK(some.orientation_rest[1]);
}

// A clean movement 0.9 m from the base stored as float32 (robomimic's observations, many
// numpy files): 20 Hz, 6 s, 0.1 m and 46 degrees.
cdmp::Trajectory float32_demo() {
  cdmp::synthetic::SlerpFamily family;
  family.axis = Eigen::Vector3d(1.0, 0.0, 0.0);
  family.start = cdmp::quat_wxyz(1.0, 0.0, 0.0, 0.0);
  family.duration = 5.95;
  family.rate_hz = 20.0;
  family.p_start = Eigen::Vector3d(0.1, 0.0, 0.9);
  family.translation = Eigen::Vector3d(0.1, 0.05, -0.05);
  cdmp::Trajectory demo = cdmp::synthetic::slerp_trajectory(
      family, Eigen::VectorXd::Constant(1, 0.8 / kDeg), "float32");
  demo.vs.reset();
  demo.as.reset();
  demo.omegas_world.reset();
  demo.domegas_world.reset();
  for (Eigen::Index j = 0; j < demo.size(); ++j) {
    for (int c = 0; c < 3; ++c) demo.ps(j, c) = static_cast<float>(demo.ps(j, c));
    Quat& q = demo.qs[static_cast<std::size_t>(j)];
    q = cdmp::quat_wxyz(static_cast<float>(q.w()), static_cast<float>(q.x()),
                        static_cast<float>(q.y()), static_cast<float>(q.z()));
  }
  return demo;
}

TEST_CASE("smoothing auto: float32 rounding is no noise; a micrometre of noise is", "[defaults]") {
  cdmp::SmoothingOptions automatic;
  automatic.automatic = true;
  const cdmp::Trajectory stored = float32_demo();
  const cdmp::SmoothingChoice none =
      cdmp::choose_smoothing(stored.ts, stored.ps, stored.qs, automatic);
  INFO("float32: noise " << none.noise_position << " m, " << none.noise_orientation << " rad");
  // The rounding of float32 is there (about 1.4e-8 m near 0.9 m): over 1e-7 of the movement's
  // range of 0.1 m, and below 1e-7 of the magnitude of the positions, 0.9 m.
  CHECK(none.noise_position > 1.2e-7 * 0.1);
  CHECK(none.noise_position < 1e-7 * 0.9);
  CHECK(none.position_s == 0.0);
  CHECK(none.orientation_s == 0.0);
  const cdmp::Trajectory noisy = with_noise(stored, 2e-6, 2e-6, 5);
  const cdmp::SmoothingChoice some =
      cdmp::choose_smoothing(noisy.ts, noisy.ps, noisy.qs, automatic);
  INFO("2 um of noise: sigma " << some.position_s << " s, " << some.orientation_s << " s");
  CHECK(some.position_s > 0.0);
  CHECK(some.orientation_s > 0.0);
}

TEST_CASE("rest to rest: no motion invented at the ends, clean or noisy, auto or given",
          "[defaults]") {
  struct Case {
    const char* what;
    cdmp::Trajectory demo;
    bool automatic;
  };
  const std::vector<Case> cases = {
      {"clean 1 kHz, auto", slerp_demo(1000.0), true},
      {"clean 1 kHz, 0.05 s", slerp_demo(1000.0), false},
      {"noisy 100 Hz, auto", with_noise(slerp_demo(100.0), 0.5 * kDeg, 0.5e-3, 3), true},
      {"noisy 100 Hz, 0.05 s", with_noise(slerp_demo(100.0), 0.5 * kDeg, 0.5e-3, 4), false},
  };
  for (const Case& c : cases) {
    cdmp::FitOptions options;
    options.smoothing.automatic = c.automatic;
    const cdmp::Trajectory prepared = cdmp::prepare_demo(c.demo, options);
    const Eigen::Index last = prepared.size() - 1;
    INFO(c.what << ": |v0| " << prepared.vs->row(0).norm() << ", |vT| "
                << prepared.vs->row(last).norm() << ", |omega0| "
                << prepared.omegas_world->row(0).norm() << ", |omegaT| "
                << prepared.omegas_world->row(last).norm());
    CHECK(prepared.vs->row(0).norm() <= 1e-4);
    CHECK(prepared.vs->row(last).norm() <= 1e-4);
    CHECK(prepared.omegas_world->row(0).norm() <= 1e-4);
    CHECK(prepared.omegas_world->row(last).norm() <= 1e-4);
  }
}

TEST_CASE("a moving end keeps its velocity and its recorded pose", "[defaults]") {
  // The middle second of the movement: both ends move fast.
  const cdmp::Trajectory whole = with_noise(slerp_demo(100.0), 0.02 * kDeg, 0.02e-3, 5);
  cdmp::Trajectory part;
  part.ts = whole.ts.segment(50, 101);
  part.ps = whole.ps.middleRows(50, 101);
  part.qs.assign(whole.qs.begin() + 50, whole.qs.begin() + 151);
  cdmp::SmoothingOptions options;
  options.automatic = true;
  const cdmp::SmoothingChoice choice = cdmp::choose_smoothing(part.ts, part.ps, part.qs, options);
  CHECK_FALSE(choice.position_rest[0]);
  CHECK_FALSE(choice.position_rest[1]);
  const MatrixX3 smooth = cdmp::smooth_positions(part.ts, part.ps, options);
  CHECK(smooth.row(0) == part.ps.row(0));
  CHECK(smooth.row(100) == part.ps.row(100));
}

TEST_CASE("accuracy: clean 1 kHz SLERP demo with the defaults, RK4 at 1 ms", "[defaults]") {
  // Issue 14, item 4: within 2.5e-5 rad and 5 um (N = 50 with exact derivatives allows 2.2e-5).
  cdmp::FitRecord record;
  const cdmp::CartesianDmp dmp = cdmp::fit(slerp_demo(1000.0), tool_defaults(), nullptr, &record);
  const Errors e = against_truth(dmp, slerp_demo(1000.0));
  INFO("N " << record.n_basis << ": max " << e.max_rad << " rad, " << e.max_m << " m");
  CHECK(record.n_basis == 50);
  CHECK(e.max_rad <= 2.5e-5);
  CHECK(e.max_m <= 5e-6);
}

TEST_CASE("accuracy: noisy 100 Hz SLERP demo (0.5 deg, 0.5 mm per axis) with the defaults",
          "[defaults]") {
  // Issue 14, item 4: RMS against the clean truth within 0.3 degree and 0.3 mm, over seeds.
  for (const unsigned seed : {11u, 12u, 13u}) {
    const cdmp::Trajectory noisy = with_noise(slerp_demo(100.0), 0.5 * kDeg, 0.5e-3, seed);
    const cdmp::CartesianDmp dmp = cdmp::fit(noisy, tool_defaults());
    const Errors e = against_truth(dmp, slerp_demo(100.0));
    INFO("seed " << seed << ": rms " << e.rms_rad / kDeg << " deg, " << e.rms_m * 1e3 << " mm");
    CHECK(e.rms_rad <= 0.3 * kDeg);
    CHECK(e.rms_m <= 0.3e-3);
  }
}

TEST_CASE("accuracy: 30 s of ten strokes at 100 Hz with noise, basis auto", "[defaults]") {
  // Issue 14, item 6: within 0.2 degree and 0.5 mm RMS of the clean truth (0.1 degree and
  // 0.1 mm of noise per axis); N = 50 is far off.
  const cdmp::Trajectory truth = strokes();
  const cdmp::Trajectory noisy = with_noise(truth, 0.1 * kDeg, 0.1e-3, 21);
  cdmp::FitRecord record;
  const cdmp::CartesianDmp dmp = cdmp::fit(noisy, tool_defaults(), nullptr, &record);
  const Errors e = against_truth(dmp, truth);
  cdmp::FitOptions fixed = tool_defaults();
  fixed.basis_search.reset();
  const Errors e50 = against_truth(cdmp::fit(noisy, fixed), truth);
  INFO("N " << record.n_basis << ": rms " << e.rms_rad / kDeg << " deg, " << e.rms_m * 1e3
            << " mm; N = 50: " << e50.rms_rad / kDeg << " deg, " << e50.rms_m * 1e3 << " mm");
  CHECK(record.n_basis > 50);
  CHECK(e.rms_rad <= 0.2 * kDeg);
  CHECK(e.rms_m <= 0.5e-3);
  CHECK(e50.rms_m > 0.5e-3);
}

TEST_CASE("basis auto on a dense recording: the N chosen reproduces every sample", "[defaults]") {
  // 30 s of strokes at 1 kHz: the search compares its candidates every 44th to 60th sample
  // (about tau / (10 N) apart); the N it takes must hold the tolerance at every one of the 30001
  // samples (N = 56 misses it: 7.1e-3 rad, 1.4 mm).
  const cdmp::Trajectory demo = strokes(1000.0);
  cdmp::FitOptions options = tool_defaults();
  options.smoothing.enabled = false;
  const cdmp::BasisSearch search;
  const int n = cdmp::choose_basis(demo, options);
  options.basis_search.reset();
  options.n_basis = n;
  const cdmp::Reproduction r =
      cdmp::reproduction_error(cdmp::fit(demo, options), demo.ts, demo.ps, demo.qs);
  INFO("N " << n << ": " << r.rms_orientation << " rad, " << r.rms_position << " m");
  CHECK(n > 50);
  CHECK(r.rms_orientation <= search.tolerance_rad);
  CHECK(r.rms_position <= search.tolerance_m);
}

TEST_CASE("the banded solve of a large basis gives the dense solve's weights", "[defaults]") {
  // N = 300 > 200 goes through the sparse band; the reference is formed densely here from
  // Basis::regressors (X^T X w = X^T F by LDLT).
  const cdmp::Trajectory demo =
      cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(3001, 0.0, 3.0));
  const cdmp::Basis basis(300, 2.0);
  const Eigen::VectorXd xs = cdmp::sample_phases(demo.ts, 3.0, 2.0);
  const MatrixX3 targets = demo.ps;
  const MatrixX3 banded =
      cdmp::solve_weights(xs, targets, Eigen::VectorXd::Ones(xs.size()), basis, 0.0);
  Eigen::MatrixXd x(xs.size(), 300);
  Eigen::VectorXd row(300);
  for (Eigen::Index j = 0; j < xs.size(); ++j) {
    basis.regressors(xs(j), row);
    x.row(j) = row.transpose();
  }
  const Eigen::MatrixXd dense = (x.transpose() * x).ldlt().solve(x.transpose() * targets);
  const double fit_banded = (x * banded - targets).norm();
  const double fit_dense = (x * dense - targets).norm();
  INFO("residual banded " << fit_banded << ", dense " << fit_dense);
  CHECK(fit_banded <= 1.0001 * fit_dense + 1e-12);
}

TEST_CASE("rollout time stamps are k dt exactly, the last at the end time", "[defaults]") {
  const cdmp::CartesianDmp dmp = cdmp::fit(slerp_demo(100.0), cdmp::FitOptions{});
  cdmp::RunOptions run;
  run.dt = 0.001;
  run.end_time = 1.999;
  const cdmp::Trajectory out = cdmp::rollout(dmp, run);
  REQUIRE(out.size() == 2000);
  for (Eigen::Index k = 0; k + 1 < out.size(); ++k) {
    CHECK(out.ts(k) == static_cast<double>(k) * 0.001);
  }
  CHECK(out.ts(out.size() - 1) == 1.999);
  run.end_time = 0.0105;  // a shortened last step
  const cdmp::Trajectory short_run = cdmp::rollout(dmp, run);
  REQUIRE(short_run.size() == 12);
  CHECK(short_run.ts(10) == 10 * 0.001);
  CHECK(short_run.ts(11) == 0.0105);
}

TEST_CASE("long rollouts take no extra step for the rounding of accumulated time", "[defaults]") {
  // 16650 steps of 1 ms add up to 16.65 - 3e-11 s: that remainder is rounding, not a step (the
  // robotasks pouring demo's tau; a step of 3e-11 s wrote its last time stamp twice).
  const cdmp::CartesianDmp dmp = cdmp::fit(slerp_demo(100.0), cdmp::FitOptions{});
  cdmp::RunOptions run;
  run.dt = 0.001;
  for (const double end : {16.65, 33.3, 99.999, 600.0}) {
    run.end_time = end;
    const cdmp::Trajectory out = cdmp::rollout(dmp, run);
    INFO("end " << end);
    CHECK(out.size() == static_cast<Eigen::Index>(std::llround(end / 0.001)) + 1);
    CHECK(out.ts(out.size() - 1) == end);
    bool increasing = true;
    for (Eigen::Index k = 1; k < out.size(); ++k)
      increasing = increasing && out.ts(k) > out.ts(k - 1);
    CHECK(increasing);
  }
}

TEST_CASE("FitRecord: recorded derivatives only when the demo had them", "[defaults]") {
  const cdmp::Trajectory estimated = slerp_demo(500.0);
  cdmp::synthetic::SlerpFamily family;
  family.rate_hz = 500.0;
  const cdmp::Trajectory recorded =
      cdmp::synthetic::slerp_trajectory(family, Eigen::VectorXd::Constant(1, 45.0), "demo");
  REQUIRE(recorded.vs.has_value());
  cdmp::FitOptions options;
  options.smoothing.automatic = true;
  cdmp::FitRecord a;
  cdmp::fit(estimated, options, nullptr, &a);
  CHECK_FALSE(a.recorded_position);
  CHECK_FALSE(a.recorded_orientation);
  cdmp::FitRecord b;
  cdmp::fit(recorded, options, nullptr, &b);
  CHECK(b.recorded_position);
  CHECK(b.recorded_orientation);
  CHECK(b.smoothing.position_s == 0.0);  // nothing was smoothed
  CHECK(b.smoothing.orientation_s == 0.0);
  CHECK(b.n_basis == 50);
  options.use_recorded_derivatives = false;
  cdmp::FitRecord c;
  cdmp::fit(recorded, options, nullptr, &c);
  CHECK_FALSE(c.recorded_position);
}
