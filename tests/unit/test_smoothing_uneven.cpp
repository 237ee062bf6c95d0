// Smoothing on an uneven grid (a clock's jitter): the bandwidths choose_smoothing tries stop at
// a window of 200 median steps either side (candidate_bandwidths in src/core/smoothing.cpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "cdmp/differentiate.hpp"
#include "cdmp/smoothing.hpp"

using cdmp::MatrixX3;
using cdmp::Quat;

namespace {

// A slow, smooth movement: positions of 0.1 m amplitude and one rotation of 0.3 rad amplitude
// over tens of seconds, which Mallows' C_p smooths with windows of seconds.
struct SlowMovement {
  MatrixX3 ps;
  std::vector<Quat> qs;
  explicit SlowMovement(const Eigen::VectorXd& ts) : ps(ts.size(), 3) {
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 2.0).normalized();
    const Quat start = cdmp::quat_wxyz(0.8, 0.2, -0.4, 0.4).normalized();
    for (Eigen::Index j = 0; j < ts.size(); ++j) {
      const double t = ts(j);
      ps.row(j) << 0.1 * std::sin(0.2 * t), 0.1 * std::cos(0.15 * t), 0.005 * t;
      qs.push_back(cdmp::qmul(cdmp::from_rotation_vector(0.3 * std::sin(0.1 * t) * axis), start));
    }
  }
};

}  // namespace

TEST_CASE("on an uneven grid the smoothing's window stays within 200 median steps, accurately",
          "[smoothing]") {
  const Eigen::Index count = 10001;  // 20 s at 500 Hz
  const double step = 0.002;
  std::mt19937_64 engine(20161115);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd even(count), jittered(count);
  for (Eigen::Index j = 0; j < count; ++j) {
    even(j) = static_cast<double>(j) * step;
    jittered(j) = even(j) + (j > 0 && j + 1 < count ? 0.02 * step * normal(engine) : 0.0);
  }
  REQUIRE(cdmp::evenly_spaced(even));
  REQUIRE_FALSE(cdmp::evenly_spaced(jittered));
  const SlowMovement truth(jittered);
  // 0.3 mm and 0.003 rad of white noise per axis.
  MatrixX3 ps = truth.ps;
  std::vector<Quat> qs = truth.qs;
  for (Eigen::Index j = 0; j < count; ++j) {
    for (int c = 0; c < 3; ++c) ps(j, c) += 3e-4 * normal(engine);
    const Eigen::Vector3d r(normal(engine), normal(engine), normal(engine));
    qs[static_cast<std::size_t>(j)] =
        cdmp::qmul(cdmp::from_rotation_vector(3e-3 * r), qs[static_cast<std::size_t>(j)]);
  }
  cdmp::SmoothingOptions options;
  options.automatic = true;
  const double cap = 200.0 * step / 3.0;  // sigma whose 3-sigma window is 200 steps
  // The same samples on the even grid: C_p's minimum lies beyond the cap there.
  const cdmp::SmoothingChoice wide = cdmp::choose_smoothing(even, ps, qs, options);
  INFO("even grid: sigma " << wide.position_s << " s, " << wide.orientation_s << " s");
  CHECK(wide.position_s > cap);
  CHECK(wide.orientation_s > cap);
  const cdmp::SmoothingChoice choice = cdmp::choose_smoothing(jittered, ps, qs, options);
  INFO("uneven grid: sigma " << choice.position_s << " s, " << choice.orientation_s << " s");
  CHECK(choice.position_s > 0.5 * cap);
  CHECK(choice.position_s <= cap);
  CHECK(choice.orientation_s > 0.5 * cap);
  CHECK(choice.orientation_s <= cap);
  // Smoothed at the capped bandwidths, the noise is mostly gone: RMS against the truth at most a
  // fifth of the noise's (whose norm has sqrt(3) times the per-axis deviation).
  const MatrixX3 smoothed = cdmp::smooth_positions(jittered, ps, choice, options.degree);
  const double rms_m = std::sqrt((smoothed - truth.ps).rowwise().squaredNorm().mean());
  const std::vector<Quat> smoothed_qs =
      cdmp::smooth_orientations(jittered, qs, choice, options.degree);
  double squares = 0.0;
  for (std::size_t j = 0; j < qs.size(); ++j) {
    squares += std::pow(cdmp::distance(smoothed_qs[j], truth.qs[j]), 2);
  }
  const double rms_rad = std::sqrt(squares / static_cast<double>(qs.size()));
  INFO("RMS against the truth: " << rms_m << " m, " << rms_rad << " rad");
  CHECK(rms_m < 0.2 * std::sqrt(3.0) * 3e-4);
  CHECK(rms_rad < 0.2 * std::sqrt(3.0) * 3e-3);
}
