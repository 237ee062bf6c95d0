// Learning from one demonstration: fit() for T in {1e3, 1e4, 1e5} samples and N in {10, 50, 200}
// kernels, the weight solve alone, and a dense least-squares reference written here (X of Eq. 25
// stored whole, X^T X formed densely: O(T N^2)) as the baseline that shows what the banded solve
// saves. Counters: items = samples, so items/s compares across T (linear cost = flat items/s).
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "bench_common.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/quaternion.hpp"
#include "cdmp/smoothing.hpp"

namespace {

// Demonstrations are built once per size and shared by every benchmark of that size.
const cdmp::Trajectory& demo_of(Eigen::Index samples, bool derivatives) {
  static std::map<std::pair<Eigen::Index, bool>, cdmp::Trajectory> cache;
  const auto key = std::make_pair(samples, derivatives);
  auto it = cache.find(key);
  if (it == cache.end()) {
    cdmp::Trajectory traj = cdmp::bench::recording(samples);
    if (!derivatives) {
      traj.vs.reset();
      traj.as.reset();
      traj.omegas_world.reset();
      traj.domegas_world.reset();
    }
    it = cache.emplace(key, std::move(traj)).first;
  }
  return it->second;
}

// The whole fit(). recorded: the demo carries analytic derivatives, which are used (prepare_demo,
// forcing targets and both weight solves). Otherwise the demo has none: smoothing (the default)
// and numerical differentiation on S^3 are included, as for a real recording.
void BM_fit(benchmark::State& state, bool recorded) {
  const cdmp::Trajectory& traj = demo_of(state.range(0), recorded);
  cdmp::FitOptions options;
  options.n_basis = static_cast<int>(state.range(1));
  for (auto _ : state) {
    const cdmp::CartesianDmp dmp = cdmp::fit(traj, options);
    benchmark::DoNotOptimize(dmp.weights_o.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// The inputs of one weight solve: phases and position forcing targets of the T-sample demo.
struct SolveInputs {
  cdmp::Basis basis;
  Eigen::VectorXd xs;      // (T)
  cdmp::MatrixX3 targets;  // (T x 3)

  explicit SolveInputs(const benchmark::State& state) {
    const cdmp::Trajectory& traj = demo_of(state.range(0), true);
    const cdmp::DmpConstants constants;
    const double tau = traj.duration();
    basis = cdmp::Basis(static_cast<int>(state.range(1)), constants.alpha_x);
    xs = cdmp::sample_phases(traj.ts, tau, constants.alpha_x);
    targets = cdmp::position_forcing_targets(traj, tau, traj.ps.row(traj.size() - 1).transpose(),
                                             constants);
  }
};

// One solve_weights (3 columns) over precomputed phases and targets.
void BM_solve_weights(benchmark::State& state) {
  const SolveInputs in(state);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(in.xs.size());
  for (auto _ : state) {
    const cdmp::MatrixX3 w = cdmp::solve_weights(in.xs, in.targets, ones, in.basis, 0.0);
    benchmark::DoNotOptimize(w.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// The baseline of solve_weights: the textbook dense solve, X (T x N) from Basis::regressors,
// (X^T X) w = X^T F by Cholesky. T <= 1e4 only: at T = 1e5, N = 200 X alone is 160 MB.
void BM_baseline_dense_solve(benchmark::State& state) {
  const SolveInputs in(state);
  const Eigen::Index n = in.basis.size();
  Eigen::MatrixXd x(in.xs.size(), n);
  Eigen::VectorXd row(n);
  for (auto _ : state) {
    for (Eigen::Index j = 0; j < in.xs.size(); ++j) {
      in.basis.regressors(in.xs(j), row);
      x.row(j) = row.transpose();
    }
    const Eigen::MatrixXd gram = x.transpose() * x;
    const Eigen::MatrixXd w = gram.ldlt().solve(x.transpose() * in.targets);
    benchmark::DoNotOptimize(w.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// The estimated-derivatives fit of T samples with each smoothing: 0 none (--no-smooth), 1 auto
// (the tools' default, --smooth auto), 2 a fixed sigma of 0.05 s (the default before auto). A
// noisy demo (range 1 = 1: 0.5 mm and 0.5 degree of white noise per axis) makes auto smooth.
// The demo of T samples without derivatives, with that noise if `noisy`.
cdmp::Trajectory smoothing_demo(Eigen::Index samples, bool noisy) {
  cdmp::Trajectory traj = demo_of(samples, false);
  if (noisy) {
    std::mt19937 random(20160101);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (Eigen::Index j = 0; j < traj.size(); ++j) {
      for (int c = 0; c < 3; ++c) traj.ps(j, c) += 0.0005 * noise(random);
      const Eigen::Vector3d r(noise(random), noise(random), noise(random));
      traj.qs[static_cast<std::size_t>(j)] = cdmp::qmul(cdmp::from_rotation_vector(0.0087266 * r),
                                                        traj.qs[static_cast<std::size_t>(j)]);
    }
  }
  return traj;
}

void BM_fit_smoothing(benchmark::State& state, int mode) {
  const cdmp::Trajectory traj = smoothing_demo(state.range(0), state.range(1) == 1);
  cdmp::FitOptions options;
  options.smoothing.enabled = mode != 0;
  options.smoothing.automatic = mode == 1;
  for (auto _ : state) {
    const cdmp::CartesianDmp dmp = cdmp::fit(traj, options);
    benchmark::DoNotOptimize(dmp.weights_o.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// The parts of the default (auto) smoothing of the same demos, as the fit calls them: 0 the
// choice (noise estimates, C_p searches, rest tests), 1 the position pass, 2 the orientation pass
// (both at that choice).
void BM_smoothing_part(benchmark::State& state, int part) {
  const cdmp::Trajectory traj = smoothing_demo(state.range(0), state.range(1) == 1);
  cdmp::SmoothingOptions options;
  options.automatic = true;
  const cdmp::SmoothingChoice choice = cdmp::choose_smoothing(traj.ts, traj.ps, traj.qs, options);
  for (auto _ : state) {
    if (part == 0) {
      const cdmp::SmoothingChoice c = cdmp::choose_smoothing(traj.ts, traj.ps, traj.qs, options);
      benchmark::DoNotOptimize(c.position_s);
    } else if (part == 1) {
      const cdmp::MatrixX3 ps = cdmp::smooth_positions(traj.ts, traj.ps, choice, options.degree);
      benchmark::DoNotOptimize(ps.data());
    } else {
      const std::vector<cdmp::Quat> qs =
          cdmp::smooth_orientations(traj.ts, traj.qs, choice, options.degree);
      benchmark::DoNotOptimize(qs.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// A long demo at a given N: T samples stretched over 50 s (100 Hz for T = 5000), recorded
// derivatives rescaled, no smoothing: the banded solve of N = 1000 kernels.
void BM_fit_long(benchmark::State& state) {
  cdmp::Trajectory traj = demo_of(state.range(0), false);
  const double scale = 50.0 / traj.duration();
  traj.ts *= scale;
  cdmp::FitOptions options;
  options.n_basis = static_cast<int>(state.range(1));
  options.smoothing.enabled = false;
  for (auto _ : state) {
    const cdmp::CartesianDmp dmp = cdmp::fit(traj, options);
    benchmark::DoNotOptimize(dmp.weights_o.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Sample counts: 1e3, 1e4, 1e5 (1 s, 10 s, 100 s at 1 kHz); --quick stops at 1e4.
std::vector<int> sample_counts(bool quick) {
  if (quick) return {1000, 10000};
  return {1000, 10000, 100000};
}

void register_all(bool quick) {
  const std::vector<int> ts = sample_counts(quick);
  const std::vector<int> ns = {10, 50, 200};
  auto* fit = benchmark::RegisterBenchmark("BM_fit", BM_fit, true);
  auto* estimated = benchmark::RegisterBenchmark("BM_fit_estimated", BM_fit, false);
  auto* solve = benchmark::RegisterBenchmark("BM_solve_weights", BM_solve_weights);
  auto* dense = benchmark::RegisterBenchmark("BM_baseline_dense_solve", BM_baseline_dense_solve);
  for (auto* b : {fit, estimated, solve, dense}) {
    b->ArgNames({"T", "N"})->Unit(benchmark::kMicrosecond);
  }
  for (const auto& [name, mode] :
       {std::pair{"BM_fit_no_smooth", 0}, {"BM_fit_smooth_auto", 1}, {"BM_fit_smooth_fixed", 2}}) {
    auto* b = benchmark::RegisterBenchmark(name, BM_fit_smoothing, mode);
    b->ArgNames({"T", "noisy"})->Unit(benchmark::kMicrosecond);
    for (const int t : ts) b->Args({t, 0})->Args({t, 1});
  }
  for (const auto& [name, part] : {std::pair{"BM_smoothing_choose", 0},
                                   {"BM_smoothing_positions", 1},
                                   {"BM_smoothing_orientations", 2}}) {
    auto* b = benchmark::RegisterBenchmark(name, BM_smoothing_part, part);
    b->ArgNames({"T", "noisy"})->Unit(benchmark::kMicrosecond);
    for (const int t : ts) b->Args({t, 1});
  }
  benchmark::RegisterBenchmark("BM_fit_long", BM_fit_long)
      ->ArgNames({"T", "N"})
      ->Unit(benchmark::kMillisecond)
      ->Args({5000, 50})
      ->Args({5000, 1000});
  for (const int t : ts) {
    estimated->Args({t, 50});
    for (const int n : ns) {
      fit->Args({t, n});
      solve->Args({t, n});
      if (t <= 10000) dense->Args({t, n});
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all(cdmp::bench::take_quick_flag(argc, argv));
  return cdmp::bench::run_benchmarks(argc, argv);
}
