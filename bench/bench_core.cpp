// The real-time path: quaternion log/exp/product, phase and basis evaluation, DmpRunner::step of
// a full Cartesian DMP and a whole rollout. Every group has a baseline measured in the same run
// (a plain std::exp, Eigen's raw product, a straightforward reference step written here), so the
// figures are read as ratios on a shared, noisy machine.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "../src/core/gaussian_kernels.hpp"
#include "bench_common.hpp"
#include "cdmp/dmp.hpp"
#include "cdmp/quaternion.hpp"
#include "cdmp/rollout.hpp"

namespace {

using cdmp::Quat;

// Inputs cycled through so the compiler cannot fold a constant argument: a power of two so that
// the index is a mask.
constexpr std::size_t kInputs = 256;

std::vector<Quat> random_unit_quats() {
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Quat> qs;
  while (qs.size() < kInputs) {
    Quat q = cdmp::quat_wxyz(u(engine), u(engine), u(engine), u(engine));
    if (q.norm() > 0.1) qs.push_back(q.normalized());
  }
  return qs;
}

std::vector<Eigen::Vector3d> random_vectors() {
  std::mt19937_64 engine(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<Eigen::Vector3d> vs(kInputs);
  for (auto& v : vs) v = Eigen::Vector3d(u(engine), u(engine), u(engine));
  return vs;
}

std::vector<double> random_scalars(double lo, double hi) {
  std::mt19937_64 engine(13);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> xs(kInputs);
  for (auto& x : xs) x = u(engine);
  return xs;
}

// ---- baselines -------------------------------------------------------------------------------

// The cheapest loop body that still runs: the floor of every per-call figure.
void BM_baseline_trivial_loop(benchmark::State& state) {
  double x = 0.0;
  for (auto _ : state) {
    x += 1.0;
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_baseline_trivial_loop);

// One std::exp of a varying argument: the unit cost of the phase and of each kernel.
void BM_baseline_exp(benchmark::State& state) {
  const auto xs = random_scalars(-3.0, 0.0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(std::exp(xs[i++ & (kInputs - 1)]));
  }
}
BENCHMARK(BM_baseline_exp);

// ---- quaternions -----------------------------------------------------------------------------

// Eigen's raw Hamilton product: the baseline of qmul (which renormalizes).
void BM_baseline_eigen_product(benchmark::State& state) {
  const auto qs = random_unit_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    const Quat r = qs[i & (kInputs - 1)] * qs[(i + 1) & (kInputs - 1)];
    benchmark::DoNotOptimize(r);
    ++i;
  }
}
BENCHMARK(BM_baseline_eigen_product);

void BM_qmul(benchmark::State& state) {
  const auto qs = random_unit_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    const Quat r = cdmp::qmul(qs[i & (kInputs - 1)], qs[(i + 1) & (kInputs - 1)]);
    benchmark::DoNotOptimize(r);
    ++i;
  }
}
BENCHMARK(BM_qmul);

void BM_qlog(benchmark::State& state) {
  const auto qs = random_unit_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d v = cdmp::qlog(qs[i++ & (kInputs - 1)]);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_qlog);

void BM_qlog_short(benchmark::State& state) {
  const auto qs = random_unit_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d v = cdmp::qlog_short(qs[i++ & (kInputs - 1)]);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_qlog_short);

void BM_qexp(benchmark::State& state) {
  const auto vs = random_vectors();
  std::size_t i = 0;
  for (auto _ : state) {
    const Quat q = cdmp::qexp(vs[i++ & (kInputs - 1)]);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_qexp);

void BM_log_difference(benchmark::State& state) {
  const auto qs = random_unit_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d v =
        cdmp::log_difference(qs[i & (kInputs - 1)], qs[(i + 1) & (kInputs - 1)]);
    benchmark::DoNotOptimize(v);
    ++i;
  }
}
BENCHMARK(BM_log_difference);

// ---- phase and basis -------------------------------------------------------------------------

void BM_phase(benchmark::State& state) {
  const auto ts = random_scalars(0.0, 2.0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cdmp::phase(ts[i++ & (kInputs - 1)], 2.0, 2.0));
  }
}
BENCHMARK(BM_phase);

// Basis::regressors for N kernels; items = kernels, so items/s compares across N.
void BM_basis_regressors(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const cdmp::Basis basis(n, 2.0);
  const auto xs = random_scalars(0.1, 1.0);
  Eigen::VectorXd out(n);
  std::size_t i = 0;
  for (auto _ : state) {
    basis.regressors(xs[i++ & (kInputs - 1)], out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_basis_regressors)->ArgName("N")->Arg(10)->Arg(50)->Arg(200);

// The kernels of Eq. 5 that a step of an N = 50 DMP evaluates (its window: 11 kernels around the
// phase), by the entry point the basis uses (the AVX2 path where the CPU has it; the label says
// which) and by the scalar std::exp path, its baseline in the same run.
void BM_gaussian_kernels(benchmark::State& state, bool scalar) {
  const cdmp::Basis basis(50, 2.0);
  constexpr Eigen::Index kFirst = 20;
  constexpr Eigen::Index kCount = 11;
  const double* c = basis.centers().data() + kFirst;
  const double* h = basis.widths().data() + kFirst;
  const auto xs = random_scalars(basis.centers()(kFirst + 6), basis.centers()(kFirst + 4));
  std::vector<double> psi(kCount);
  std::size_t i = 0;
  for (auto _ : state) {
    const double x = xs[i++ & (kInputs - 1)];
    const double cutoff = cdmp::Basis::kLogKernelCutoff;
    benchmark::DoNotOptimize(
        scalar ? cdmp::detail::gaussian_kernels_scalar(c, h, x, kCount, cutoff, psi.data())
               : cdmp::detail::gaussian_kernels(c, h, x, kCount, cutoff, psi.data()));
    benchmark::ClobberMemory();
  }
  state.SetLabel(scalar                                        ? "std::exp"
                 : cdmp::detail::gaussian_kernels_vectorized() ? "avx2"
                                                               : "std::exp");
}
BENCHMARK_CAPTURE(BM_gaussian_kernels, dispatched, false);
BENCHMARK_CAPTURE(BM_gaussian_kernels, baseline_scalar, true);

// ---- step and rollout ------------------------------------------------------------------------

// Steps per reset: one 2 s movement at 1 kHz, so the phase covers what a controller sees.
constexpr int kStepsPerRun = 2000;
constexpr double kServoDt = 0.001;

// Kernels below this fraction of the largest one are left out by the banded reference step:
// exp(-27.6) = 1e-12, so the forcing term changes by at most 1e-12 of its size (relative).
constexpr double kLogKernelCutoff = -27.631021115928547;

// A straightforward Euler step of the same Cartesian DMP (rollout.hpp, Integrator::euler),
// written for clarity with plain loops, the paper's Eq. 11 update. full: every kernel evaluated,
// the baseline of DmpRunner::step (a ratio near 1 means the library adds no overhead). banded:
// only the kernels within kLogKernelCutoff of the nearest one (bisection on the decreasing
// centers, then outwards), which is what a step exploiting the local basis would cost.
class ReferenceStep {
 public:
  ReferenceStep(const cdmp::CartesianDmp& dmp, bool banded)
      : dmp_(dmp), banded_(banded), psi_(static_cast<std::size_t>(dmp.basis.size())) {
    reset();
  }
  void reset() {
    t_ = 0.0;
    p_ = dmp_.p0;
    z_ = dmp_.tau * dmp_.v0;
    q_ = dmp_.q0;
    eta_ = dmp_.tau * dmp_.omega0_world;
  }
  void step(double dt) {
    const auto& c = dmp_.constants;
    const double tau = dmp_.tau;
    const double x = std::exp(-c.alpha_x * t_ / tau);
    const Eigen::VectorXd& centers = dmp_.basis.centers();
    const Eigen::VectorXd& widths = dmp_.basis.widths();
    const auto exponent = [&](Eigen::Index i) {
      const double d = x - centers(i);
      return -widths(i) * d * d;
    };
    const Eigen::Index n = dmp_.basis.size();
    Eigen::Index lo = 0;
    Eigen::Index hi = n - 1;
    double top = 0.0;
    if (banded_) {
      const double* first = centers.data();
      Eigen::Index k = std::lower_bound(first, first + n, x, std::greater<double>()) - first;
      if (k == n || (k > 0 && exponent(k - 1) > exponent(k))) --k;
      top = exponent(k);
      lo = hi = k;
      while (lo > 0 && exponent(lo - 1) - top > kLogKernelCutoff) --lo;
      while (hi + 1 < n && exponent(hi + 1) - top > kLogKernelCutoff) ++hi;
    }
    double sum = 0.0;
    for (Eigen::Index i = lo; i <= hi; ++i) {
      psi_[static_cast<std::size_t>(i)] = std::exp(exponent(i) - top);
      sum += psi_[static_cast<std::size_t>(i)];
    }
    Eigen::Vector3d fp = Eigen::Vector3d::Zero();
    Eigen::Vector3d fo = Eigen::Vector3d::Zero();
    for (Eigen::Index i = lo; i <= hi; ++i) {
      const double phi = psi_[static_cast<std::size_t>(i)] * x / sum;
      fp += phi * dmp_.weights_p.row(i).transpose();
      fo += phi * dmp_.weights_o.row(i).transpose();
    }
    const Eigen::Vector3d zdot = (c.alpha_z * (c.beta_z * (dmp_.goal_p - p_) - z_) + fp) / tau;
    const Eigen::Vector3d etadot =
        (c.alpha_z * (c.beta_z * 2.0 * cdmp::log_difference(dmp_.goal_o, q_) - eta_) + fo) / tau;
    p_ += dt * z_ / tau;
    z_ += dt * zdot;
    q_ = cdmp::qmul(cdmp::qexp(dt / (2.0 * tau) * eta_), q_);
    eta_ += dt * etadot;
    t_ += dt;
  }
  const Eigen::Vector3d& p() const { return p_; }
  const Quat& q() const { return q_; }

 private:
  cdmp::CartesianDmp dmp_;
  bool banded_;
  std::vector<double> psi_;
  double t_ = 0.0;
  Eigen::Vector3d p_, z_, eta_;
  Quat q_;
};

// Args: N, banded (0/1). Before timing, 2000 steps of the reference are checked against
// DmpRunner::step, so the baseline computes the same thing.
void BM_baseline_reference_step(benchmark::State& state) {
  const cdmp::CartesianDmp dmp = cdmp::bench::fitted_dmp(static_cast<int>(state.range(0)));
  ReferenceStep ref(dmp, state.range(1) != 0);
  cdmp::DmpRunner runner(dmp);
  for (int k = 0; k < kStepsPerRun; ++k) {
    ref.step(kServoDt);
    runner.step(kServoDt);
  }
  const double gap =
      (ref.p() - runner.state().p).norm() + cdmp::distance(ref.q(), runner.state().q);
  if (!(gap < 1e-9)) {
    state.SkipWithError("the reference step does not follow DmpRunner::step");
    return;
  }
  ref.reset();
  int k = 0;
  for (auto _ : state) {
    ref.step(kServoDt);
    benchmark::DoNotOptimize(ref.p().data());
    if (++k == kStepsPerRun) {
      ref.reset();
      k = 0;
    }
  }
}
BENCHMARK(BM_baseline_reference_step)->ArgNames({"N", "banded"})->Args({50, 0})->Args({50, 1});

// DmpRunner::step of a Cartesian DMP (3 position + 3 orientation DOF); reset every 2000 steps
// (the reset is inside the timing, 1/2000 of it).
void BM_step(benchmark::State& state, cdmp::Integrator integrator) {
  cdmp::DmpRunner runner(cdmp::bench::fitted_dmp(static_cast<int>(state.range(0))), integrator);
  int k = 0;
  for (auto _ : state) {
    runner.step(kServoDt);
    benchmark::DoNotOptimize(runner.state().p.data());
    if (++k == kStepsPerRun) {
      runner.reset();
      k = 0;
    }
  }
}
BENCHMARK_CAPTURE(BM_step, euler, cdmp::Integrator::euler)
    ->ArgName("N")
    ->Arg(10)
    ->Arg(50)
    ->Arg(200);
BENCHMARK_CAPTURE(BM_step, rk4, cdmp::Integrator::rk4)->ArgName("N")->Arg(50);

// 2000 steps of a DmpRunner with nothing stored: the baseline of rollout(), per sample.
void BM_baseline_step_loop(benchmark::State& state) {
  const cdmp::CartesianDmp dmp = cdmp::bench::fitted_dmp(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    cdmp::DmpRunner runner(dmp);
    for (int k = 0; k < kStepsPerRun; ++k) runner.step(kServoDt);
    benchmark::DoNotOptimize(runner.state().p.data());
  }
  state.SetItemsProcessed(state.iterations() * kStepsPerRun);
}
BENCHMARK(BM_baseline_step_loop)->ArgName("N")->Arg(50);

// A whole rollout of the 2 s DMP at 1 ms (2001 samples with all derivatives); items = samples.
void BM_rollout(benchmark::State& state) {
  const cdmp::CartesianDmp dmp = cdmp::bench::fitted_dmp(static_cast<int>(state.range(0)));
  cdmp::RunOptions options;
  options.dt = kServoDt;
  Eigen::Index samples = 0;
  for (auto _ : state) {
    const cdmp::Trajectory traj = cdmp::rollout(dmp, options);
    samples = traj.size();
    benchmark::DoNotOptimize(traj.ps.data());
  }
  state.SetItemsProcessed(state.iterations() * samples);
}
BENCHMARK(BM_rollout)->ArgName("N")->Arg(50);

}  // namespace

int main(int argc, char** argv) {
  cdmp::bench::take_quick_flag(argc, argv);  // every benchmark here is small
  return cdmp::bench::run_benchmarks(argc, argv);
}
