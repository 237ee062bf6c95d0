// Smoothing of positions and of orientations on S^3, ends kept.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <random>

#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "cdmp/smoothing.hpp"
#include "dmp_test_support.hpp"

using cdmp::MatrixX3;
using cdmp::Quat;

namespace {

// Uniform noise in [-amplitude, amplitude] from a fixed-seed mt19937_64 (the same on every
// platform, unlike the std distributions).
class UniformNoise {
 public:
  explicit UniformNoise(std::uint64_t seed) : engine_(seed) {}
  double operator()(double amplitude) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;  // [0, 1)
    return amplitude * (2.0 * u - 1.0);
  }

 private:
  std::mt19937_64 engine_;
};

double rms_orientation_error(const std::vector<Quat>& a, const std::vector<Quat>& b) {
  double sum = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) sum += std::pow(cdmp::distance(a[j], b[j]), 2);
  return std::sqrt(sum / static_cast<double>(a.size()));
}

}  // namespace

TEST_CASE("degree-2 smoothing reproduces quadratics, ends included", "[smoothing]") {
  const Eigen::VectorXd ts = cdmp::test::jittered_grid(0.0, 3.0, 120);
  MatrixX3 ps(ts.size(), 3);
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    const double t = ts(j);
    ps.row(j) << 1.0 + 2.0 * t, 0.5 - t * t, 3.0 * t * t - t;
  }
  cdmp::SmoothingOptions options;
  options.bandwidth_s = 0.2;
  CHECK(cdmp::test::max_row_error(cdmp::smooth_positions(ts, ps, options), ps) < 1e-10);
}

TEST_CASE("orientation smoothing reproduces a rotation with a quadratic angle", "[smoothing]") {
  // q(t) = from_rotation_vector(theta(t) n) * q_c: in the chart at any sample the rotation vectors
  // are (theta_k - theta_j) n, a quadratic in t, which the local quadratic keeps exactly.
  const Eigen::VectorXd ts = cdmp::test::jittered_grid(0.0, 2.0, 150);
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, -1.0, 2.0).normalized();
  const Quat qc = cdmp::quat_wxyz(0.3, -0.5, 0.6, 0.5).normalized();
  std::vector<Quat> qs;
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    const double theta = 0.2 + 0.8 * ts(j) - 0.3 * ts(j) * ts(j);
    qs.push_back(cdmp::qmul(cdmp::from_rotation_vector(theta * n), qc));
  }
  std::vector<Quat> flipped = qs;
  for (std::size_t j = 1; j < flipped.size(); j += 4) flipped[j].coeffs() = -flipped[j].coeffs();
  cdmp::SmoothingOptions options;
  options.bandwidth_s = 0.1;
  const std::vector<Quat> out = cdmp::smooth_orientations(ts, flipped, options);
  CHECK(cdmp::test::max_orientation_error(out, qs) < 1e-10);
  for (std::size_t j = 0; j < out.size(); ++j) {
    CHECK(cdmp::qdot(out[j], flipped[j]) > 0.0);  // each output keeps its input's sign
  }
}

TEST_CASE("noisy positions: less noise, the recorded start and goal", "[smoothing]") {
  const cdmp::Trajectory truth =
      cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(601, 0.0, 10.0));
  UniformNoise noise(20261212);
  MatrixX3 noisy = truth.ps;
  for (Eigen::Index j = 0; j < noisy.rows(); ++j) {
    for (int c = 0; c < 3; ++c) noisy(j, c) += noise(1e-3);
  }
  const cdmp::SmoothingOptions options;  // the default
  const MatrixX3 smooth = cdmp::smooth_positions(truth.ts, noisy, options);
  CHECK(smooth.row(0) == noisy.row(0));
  CHECK(smooth.row(smooth.rows() - 1) == noisy.row(noisy.rows() - 1));
  const double before =
      std::sqrt((noisy - truth.ps).squaredNorm() / static_cast<double>(noisy.rows()));
  const double after =
      std::sqrt((smooth - truth.ps).squaredNorm() / static_cast<double>(smooth.rows()));
  INFO("rms error " << before << " -> " << after);
  CHECK(after < 0.5 * before);
}

TEST_CASE("stair-stepped orientations: smoothed on S^3, ends kept, angular velocity recovered",
          "[smoothing]") {
  // The analytic movement with a zero-order hold in about 15 % of the samples (each held sample
  // repeats its predecessor), as in the Franka recordings, at up to 0.3 degrees per sample.
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(601, 0.0, 2.0);
  const cdmp::Trajectory truth = cdmp::test::analytic_movement(ts);
  UniformNoise noise(7);
  std::vector<Quat> held = truth.qs;
  int holds = 0;
  for (std::size_t j = 1; j + 1 < held.size(); ++j) {
    if (noise(1.0) < -0.7) {  // probability 0.15
      held[j] = held[j - 1];
      ++holds;
    }
  }
  REQUIRE(holds > 60);
  const cdmp::SmoothingOptions options;  // the default
  const std::vector<Quat> smooth = cdmp::smooth_orientations(ts, held, options);
  CHECK(smooth.front().coeffs() == held.front().coeffs());
  CHECK(smooth.back().coeffs() == held.back().coeffs());
  CHECK(cdmp::test::max_norm_defect(smooth) < 1e-14);
  const double before = rms_orientation_error(held, truth.qs);
  const double after = rms_orientation_error(smooth, truth.qs);
  const cdmp::AngularDerivatives raw = cdmp::angular_derivatives(ts, held);
  const cdmp::AngularDerivatives fine = cdmp::angular_derivatives(ts, smooth);
  const double omega_raw = cdmp::test::max_row_error(raw.omegas_world, *truth.omegas_world);
  const double omega_fine = cdmp::test::max_row_error(fine.omegas_world, *truth.omegas_world);
  INFO("rms orientation error " << before << " -> " << after << " rad; max omega error "
                                << omega_raw << " -> " << omega_fine << " rad/s");
  CHECK(after < 0.5 * before);
  CHECK(omega_fine < 0.2 * omega_raw);
}

TEST_CASE("smoothing options are checked; disabled smoothing passes the poses through",
          "[smoothing]") {
  const cdmp::Trajectory truth =
      cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(20, 0.0, 1.0));
  cdmp::SmoothingOptions bad;
  bad.bandwidth_s = 0.0;
  CHECK_THROWS_AS(cdmp::smooth_positions(truth.ts, truth.ps, bad), cdmp::UsageError);
  bad.bandwidth_s = 0.1;
  bad.degree = 5;
  CHECK_THROWS_AS(cdmp::smooth_orientations(truth.ts, truth.qs, bad), cdmp::UsageError);
  cdmp::SmoothingOptions off;
  off.enabled = false;
  const cdmp::Trajectory same = cdmp::smooth_poses(truth, off);
  CHECK(same.ps == truth.ps);
  CHECK(cdmp::test::max_orientation_error(same.qs, truth.qs) == 0.0);
  CHECK_FALSE(same.vs.has_value());
  CHECK_THROWS_AS(cdmp::smooth_positions(truth.ts, truth.ps.topRows(5), cdmp::SmoothingOptions{}),
                  cdmp::DataError);
}

TEST_CASE("an even grid's shared smoother row gives what each sample's own row gives",
          "[smoothing]") {
  // On an evenly spaced grid the interior samples share one row and one log per pair of samples;
  // moving one time stamp by 1e-5 of a step (beyond the even-grid tolerance, 1e-6 of a step)
  // makes every sample compute its own row and logs. The two agree to what that move changes
  // (the moved sample's value, by its speed times 2e-8 s: about 4e-8 here), far below any error
  // in an index or a sign of the shared path (of the order of the 1e-3 noise).
  const Eigen::VectorXd even = Eigen::VectorXd::LinSpaced(1501, 0.0, 3.0);
  UniformNoise noise(41);
  for (const double bandwidth : {0.05, 0.0123}) {
    cdmp::SmoothingOptions options;
    options.bandwidth_s = bandwidth;
    Eigen::VectorXd uneven = even;
    uneven(700) += 1e-5 * (even(1) - even(0));
    cdmp::Trajectory truth = cdmp::test::analytic_movement(even);
    MatrixX3 ps = truth.ps;
    std::vector<Quat> qs = truth.qs;
    for (Eigen::Index j = 0; j < ps.rows(); ++j) {
      for (int c = 0; c < 3; ++c) ps(j, c) += noise(1e-3);
      qs[static_cast<std::size_t>(j)] = cdmp::qmul(
          cdmp::from_rotation_vector(Eigen::Vector3d(noise(2e-3), noise(2e-3), noise(2e-3))),
          qs[static_cast<std::size_t>(j)]);
    }
    INFO("sigma " << bandwidth);
    CHECK(cdmp::test::max_row_error(cdmp::smooth_positions(even, ps, options),
                                    cdmp::smooth_positions(uneven, ps, options)) < 1e-7);
    // Orientations in the chart of each sample on both grids (the even grid's default, charts
    // shared by blocks of samples, is compared with this below).
    CHECK(cdmp::test::max_orientation_error(
              cdmp::detail::smooth_orientations_in_charts(even, qs, options, 1),
              cdmp::smooth_orientations(uneven, qs, options)) < 1e-7);
  }
}

namespace {

// The largest angle between two samples at most `span` samples apart.
double largest_angle(const std::vector<Quat>& qs, std::size_t span) {
  double out = 0.0;
  for (std::size_t j = 0; j < qs.size(); ++j) {
    for (std::size_t k = j + 1; k <= j + span && k < qs.size(); ++k) {
      out = std::max(out, cdmp::distance(qs[j], qs[k]));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("orientations in charts shared by blocks of samples: what the per-sample chart gives",
          "[smoothing]") {
  // An even grid's default smooths each block of at most 3 h samples (h the shared row's half
  // width) in the chart at its middle sample, with the third-order term by which that chart
  // differs from each sample's own added (smoothing.cpp), and passes from chart to chart over
  // h / 2 samples. About a fixed axis every chart gives the same (the logs add, the term is
  // zero): equal to rounding. On a strongly rotating noisy movement (two rotations about
  // different axes, up to 2.3 rad/s) the difference from each sample's own chart stays below the
  // bound of the term left out without the correction, |b| sum |w_k| |a_k - abar|^2 / 12 <=
  // theta_b theta_w^2 / 8 (sum |w_k| < 1.5 for a local quadratic, theta_b the largest angle over
  // the 1.75 h + 1 samples from a chart's centre to its farthest output, theta_w over a window
  // of 2 h), and is a small part (0.2 %) of the smoothing's own error against the truth.
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(3001, 0.0, 3.0);
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, -1.0, 2.0).normalized();
  std::vector<Quat> fixed_axis;
  for (Eigen::Index j = 0; j < ts.size(); ++j) {
    fixed_axis.push_back(cdmp::from_rotation_vector(std::sin(1.7 * ts(j)) * n));
  }
  const cdmp::Trajectory truth = cdmp::test::analytic_movement(ts);
  UniformNoise noise(7);
  std::vector<Quat> noisy = truth.qs;
  for (Quat& q : noisy) {
    q = cdmp::qmul(
        cdmp::from_rotation_vector(Eigen::Vector3d(noise(0.015), noise(0.015), noise(0.015))), q);
  }
  for (const double sigma : {0.02, 0.05, 0.1}) {
    INFO("sigma " << sigma);
    cdmp::SmoothingOptions options;
    options.bandwidth_s = sigma;
    const auto h = static_cast<std::size_t>(std::floor(3.0 * sigma / 0.001 + 1e-6));
    CHECK(cdmp::test::max_orientation_error(
              cdmp::smooth_orientations(ts, fixed_axis, options),
              cdmp::detail::smooth_orientations_in_charts(ts, fixed_axis, options, 1)) < 1e-12);
    const std::vector<Quat> own =
        cdmp::detail::smooth_orientations_in_charts(ts, noisy, options, 1);
    const std::vector<Quat> shared = cdmp::smooth_orientations(ts, noisy, options);
    const double difference = cdmp::test::max_orientation_error(shared, own);
    const double theta_b = largest_angle(truth.qs, h + 3 * h / 4 + 1);
    const double theta_w = largest_angle(truth.qs, 2 * h);
    CHECK(difference > 0.0);  // the two paths are different computations
    CHECK(difference <= theta_b * theta_w * theta_w / 8.0);
    CHECK(difference < 0.002 * rms_orientation_error(own, truth.qs));
    // The passes from chart to chart and the interpolated correction add no visible step to
    // the estimated angular velocity and acceleration: their differences from the own charts'
    // are a small part of the smoothing's own errors in them (2 % and 10 %; the blend of two
    // charts at every sample that this replaced had up to 1.7 % and 99 %).
    const cdmp::AngularDerivatives d_own = cdmp::angular_derivatives(ts, own);
    const cdmp::AngularDerivatives d_shared = cdmp::angular_derivatives(ts, shared);
    CHECK(cdmp::test::max_row_error(d_shared.omegas_world, d_own.omegas_world) <
          0.02 * cdmp::test::max_row_error(d_own.omegas_world, *truth.omegas_world));
    CHECK(cdmp::test::max_row_error(d_shared.domegas_world, d_own.domegas_world) <
          0.1 * cdmp::test::max_row_error(d_own.domegas_world, *truth.domegas_world));
  }
}

TEST_CASE("on an even grid the smoother is the same filter at every interior sample",
          "[smoothing]") {
  // 1 kHz time stamps k * 0.001 and sigma 0.05 s: the samples 150 steps away lie exactly at
  // 3 sigma, and their rounded differences fall on either side of 0.15. Every interior sample must
  // still weigh them alike, so that smoothing a signal shifted by one sample shifts the result.
  const Eigen::Index count = 3000;
  Eigen::VectorXd ts(count);
  MatrixX3 ps(count, 3);
  MatrixX3 shifted(count, 3);
  for (Eigen::Index k = 0; k < count; ++k) {
    ts(k) = static_cast<double>(k) * 0.001;
    for (int c = 0; c < 3; ++c) {
      ps(k, c) = std::sin(0.7 * static_cast<double>(k) + c);
      shifted(k, c) = std::sin(0.7 * static_cast<double>(k + 1) + c);
    }
  }
  const cdmp::SmoothingOptions options;  // sigma 0.05 s
  const MatrixX3 a = cdmp::smooth_positions(ts, ps, options);
  const MatrixX3 b = cdmp::smooth_positions(ts, shifted, options);
  double worst = 0.0;
  for (Eigen::Index j = 200; j + 201 < count; ++j) {
    worst = std::max(worst, (b.row(j) - a.row(j + 1)).norm());
  }
  CHECK(worst < 1e-12);
}

TEST_CASE("Mallows' C_p by the periodic extension equals C_p by smoothing", "[smoothing]") {
  // A rest-to-rest minimum-jerk movement at 1 kHz with 0.5 mm of noise: both ends at rest, so
  // the periodic extension applies up to a window of the whole recording; beyond, and with a
  // moving end, the recording is smoothed. The two agree to rounding (1e-9 of n noise^2, the
  // scale of C_p; a wrong lag, mirror or end term is of the order of the residuals).
  const Eigen::Index count = 1001;
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(count, 0.0, 1.0);
  UniformNoise noise(3);
  MatrixX3 rest(count, 3);
  MatrixX3 moving(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const double s = ts(j);
    const double shape = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
    for (int c = 0; c < 3; ++c) {
      rest(j, c) = 0.1 * (c + 1) * shape + noise(0.5e-3 * std::sqrt(3.0));
      moving(j, c) = rest(j, c) + 0.5 * s;  // 0.5 m/s at both ends
    }
  }
  const double sigma_noise = cdmp::noise_level(ts, rest);
  const double scale = 3.0 * count * sigma_noise * sigma_noise;
  int periodic_count = 0;
  for (const double sigma : {0.0007, 0.004, 0.0226, 0.064, 0.181, 0.4}) {
    for (const int degree : {0, 2, 3}) {
      INFO("sigma " << sigma << " degree " << degree);
      bool periodic = false;
      const double fast =
          cdmp::detail::mallows_cp(ts, rest, sigma_noise, sigma, degree, false, &periodic);
      const double direct = cdmp::detail::mallows_cp(ts, rest, sigma_noise, sigma, degree, true);
      CHECK(std::abs(fast - direct) <= 1e-9 * scale);
      CHECK(periodic == (sigma < 0.4));  // 3 sigma = 1.2 s: more than the mirrored samples
      periodic_count += periodic ? 1 : 0;
      // (Below sigma = 0.02 s the rest test looks at too few samples to see 0.5 m/s in this
      // noise, and mirrors both ends.)
      if (sigma < 0.02) continue;
      bool moving_periodic = true;
      const double moving_fast =
          cdmp::detail::mallows_cp(ts, moving, sigma_noise, sigma, degree, false, &moving_periodic);
      CHECK_FALSE(moving_periodic);
      CHECK(moving_fast == cdmp::detail::mallows_cp(ts, moving, sigma_noise, sigma, degree, true));
    }
  }
  CHECK(periodic_count == 15);
}

TEST_CASE("smoothing at a SmoothingChoice gives what the options give", "[smoothing]") {
  // The fit smooths at choose_smoothing's sigmas with its noise estimates and rest tests; the
  // result must be the one smooth_positions / smooth_orientations compute from scratch.
  const cdmp::Trajectory truth =
      cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(801, 0.0, 4.0));
  UniformNoise noise(20261218);
  MatrixX3 ps = truth.ps;
  std::vector<Quat> qs = truth.qs;
  for (Eigen::Index j = 0; j < ps.rows(); ++j) {
    for (int c = 0; c < 3; ++c) ps(j, c) += noise(5e-4);
    const Eigen::Vector3d r(noise(5e-3), noise(5e-3), noise(5e-3));
    qs[static_cast<std::size_t>(j)] =
        cdmp::qmul(cdmp::from_rotation_vector(r), qs[static_cast<std::size_t>(j)]);
  }
  cdmp::SmoothingOptions automatic;
  automatic.automatic = true;
  for (const cdmp::SmoothingOptions& options : {automatic, cdmp::SmoothingOptions{}}) {
    const cdmp::SmoothingChoice choice = cdmp::choose_smoothing(truth.ts, ps, qs, options);
    CHECK(choice.position_s > 0.0);
    CHECK(choice.orientation_s > 0.0);
    CHECK(cdmp::smooth_positions(truth.ts, ps, choice, options.degree) ==
          cdmp::smooth_positions(truth.ts, ps, options));
    const std::vector<Quat> a = cdmp::smooth_orientations(truth.ts, qs, choice, options.degree);
    const std::vector<Quat> b = cdmp::smooth_orientations(truth.ts, qs, options);
    REQUIRE(a.size() == b.size());
    for (std::size_t j = 0; j < a.size(); ++j) CHECK(a[j].coeffs() == b[j].coeffs());
  }
  cdmp::SmoothingChoice none;  // sigma 0: the input back
  CHECK(cdmp::smooth_positions(truth.ts, ps, none, 2) == ps);
}

TEST_CASE("stamps rounded as written are an even grid; a clock's jitter is not", "[smoothing]") {
  // 60 Hz over 16.65 s written with 10 significant digits (data/robotasks: 2e-7 of a step off
  // the grid) take the even grid's paths, the periodic C_p among them, with the result of the
  // exact grid to 1e-6 of C_p's scale; a jitter of 1e-3 of a step takes the per-sample paths.
  const Eigen::Index count = 1000;
  const Eigen::VectorXd exact = Eigen::VectorXd::LinSpaced(count, 1.0 / 60.0, 16.65);
  Eigen::VectorXd written(count), jittered(count);
  for (Eigen::Index j = 0; j < count; ++j) {
    char text[32];
    std::snprintf(text, sizeof text, "%.10g", exact(j));
    written(j) = std::strtod(text, nullptr);
    jittered(j) = exact(j) + (j % 2 == 0 ? 1e-3 : -1e-3) / 60.0;
  }
  REQUIRE((written - exact).cwiseAbs().maxCoeff() > 1e-9);  // the rounding is there
  UniformNoise noise(5);
  MatrixX3 ys(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const double s = (exact(j) - exact(0)) / (exact(count - 1) - exact(0));
    const double shape = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
    for (int c = 0; c < 3; ++c) ys(j, c) = 0.1 * (c + 1) * shape + noise(0.5e-3 * std::sqrt(3.0));
  }
  const double sigma_noise = cdmp::noise_level(exact, ys);
  const double scale = 3.0 * count * sigma_noise * sigma_noise;
  const double sigma = 0.1;
  bool on_exact = false, on_written = false, on_jittered = true;
  const double cp_exact =
      cdmp::detail::mallows_cp(exact, ys, sigma_noise, sigma, 2, false, &on_exact);
  const double cp_written =
      cdmp::detail::mallows_cp(written, ys, sigma_noise, sigma, 2, false, &on_written);
  cdmp::detail::mallows_cp(jittered, ys, sigma_noise, sigma, 2, false, &on_jittered);
  CHECK(on_exact);
  CHECK(on_written);
  CHECK_FALSE(on_jittered);
  CHECK(std::abs(cp_written - cp_exact) <= 1e-6 * scale);
  CHECK(std::abs(cdmp::noise_level(written, ys) - sigma_noise) <= 1e-6 * sigma_noise);
}
