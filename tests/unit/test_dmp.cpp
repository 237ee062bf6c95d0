// Phase (Eq. 3) and basis (Eqs. 4, 5, 25).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "../../src/core/gaussian_kernels.hpp"
#include "cdmp/dmp.hpp"
#include "cdmp/error.hpp"

TEST_CASE("the phase solves tau dx/dt = -alpha_x x with x(0) = 1", "[dmp]") {
  const double tau = 1.7;
  const double alpha_x = 2.0;
  CHECK(cdmp::phase(0.0, tau, alpha_x) == 1.0);
  CHECK(cdmp::phase(tau, tau, alpha_x) == Approx(std::exp(-alpha_x)).epsilon(1e-15));
  // A central difference of the phase against the right-hand side of Eq. 3.
  const double h = 1e-5;
  for (const double t : {0.1, 0.8, 2.5}) {
    const double dxdt =
        (cdmp::phase(t + h, tau, alpha_x) - cdmp::phase(t - h, tau, alpha_x)) / (2 * h);
    CHECK(tau * dxdt == Approx(-alpha_x * cdmp::phase(t, tau, alpha_x)).epsilon(1e-9));
  }
}

TEST_CASE("the basis has the centers and widths of Eq. 5", "[dmp]") {
  for (const int n : {2, 3, 10, 50}) {
    const double alpha_x = 2.0;
    const cdmp::Basis basis(n, alpha_x);
    REQUIRE(basis.size() == n);
    CHECK(basis.centers()(0) == 1.0);
    CHECK(basis.centers()(n - 1) == Approx(std::exp(-alpha_x)).epsilon(1e-15));
    for (int i = 0; i < n; ++i) {
      // c_i with the paper's 1-based i: exp(-alpha_x (i-1)/(N-1)).
      const int paper_i = i + 1;
      CHECK(basis.centers()(i) ==
            Approx(std::exp(-alpha_x * (paper_i - 1.0) / (n - 1.0))).epsilon(1e-15));
    }
    for (int i = 0; i + 1 < n; ++i) {
      const double gap = basis.centers()(i + 1) - basis.centers()(i);
      CHECK(basis.widths()(i) == Approx(1.0 / (gap * gap)).epsilon(1e-14));
    }
    CHECK(basis.widths()(n - 1) == basis.widths()(n - 2));
  }
}

TEST_CASE("regressors are psi_i x / sum psi, also far outside the centers", "[dmp]") {
  const cdmp::Basis basis(25, 2.0);
  Eigen::VectorXd out(25);
  for (const double x : {1.0, 0.6, 0.2, 0.135}) {
    basis.regressors(x, out);
    Eigen::VectorXd psi(25);
    for (int i = 0; i < 25; ++i) {
      const double d = x - basis.centers()(i);
      psi(i) = std::exp(-basis.widths()(i) * d * d);  // Eq. 5 directly
    }
    const Eigen::VectorXd expected = psi * x / psi.sum();
    CHECK((out - expected).norm() < 1e-14);
    CHECK(out.sum() == Approx(x).epsilon(1e-14));
  }
  // Long after tau: every psi_i underflows to 0 in the direct formula, the regressors stay finite
  // and still sum to x.
  const cdmp::Basis fine(100, 2.0);
  Eigen::VectorXd row(100);
  const double x = 1e-6;
  fine.regressors(x, row);
  REQUIRE(row.allFinite());
  CHECK(row.sum() == Approx(x).epsilon(1e-12));
  CHECK(row(99) == Approx(x).epsilon(1e-12));  // all weight on the last kernel
}

TEST_CASE("basis construction rejects bad sizes and widths", "[dmp]") {
  CHECK_THROWS_AS(cdmp::Basis(1, 2.0), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::Basis(10, 0.0), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::Basis(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(2)), cdmp::DataError);
  CHECK_THROWS_AS(cdmp::Basis(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1)), cdmp::DataError);
  Eigen::VectorXd widths = Eigen::VectorXd::Ones(3);
  widths(1) = 0.0;
  CHECK_THROWS_AS(cdmp::Basis(Eigen::VectorXd::Ones(3), widths), cdmp::DataError);
  widths(1) = NAN;
  CHECK_THROWS_AS(cdmp::Basis(Eigen::VectorXd::Ones(3), widths), cdmp::DataError);
  const cdmp::Basis from_file(cdmp::Basis(5, 2.0).centers(), cdmp::Basis(5, 2.0).widths());
  CHECK(from_file.size() == 5);
}

namespace {

// The regressors of Eq. 25 with the 1e-12 cutoff evaluated over every kernel: the reference of
// Basis::active_regressors (exponents of Eq. 5, kernels more than kLogKernelCutoff below the
// largest set to 0).
Eigen::VectorXd cutoff_regressors_everywhere(const cdmp::Basis& basis, double x) {
  const Eigen::Index n = basis.size();
  Eigen::VectorXd e(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = x - basis.centers()(i);
    e(i) = -basis.widths()(i) * d * d;
  }
  const double top = e.maxCoeff();
  Eigen::VectorXd psi(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    psi(i) = e(i) - top > cdmp::Basis::kLogKernelCutoff ? std::exp(e(i) - top) : 0.0;
  }
  return psi * x / psi.sum();
}

// active_regressors on `basis` at `x`: the full row (NaN outside the returned range, which must
// not be read) and checks against the reference and against regressors().
void check_active(const cdmp::Basis& basis, double x) {
  const Eigen::Index n = basis.size();
  Eigen::VectorXd out = Eigen::VectorXd::Constant(n, NAN);
  const cdmp::Basis::KernelRange range = basis.active_regressors(x, out);
  REQUIRE(range.first >= 0);
  REQUIRE(range.count >= 1);
  REQUIRE(range.first + range.count <= n);
  Eigen::VectorXd row = Eigen::VectorXd::Zero(n);
  row.segment(range.first, range.count) = out.segment(range.first, range.count);
  const Eigen::VectorXd reference = cutoff_regressors_everywhere(basis, x);
  INFO("N " << n << ", x " << x);
  // The same kernels are kept: every kernel the reference keeps lies inside the range.
  for (Eigen::Index i = 0; i < n; ++i) {
    if (reference(i) != 0.0) CHECK((i >= range.first && i < range.first + range.count));
  }
  CHECK((row - reference).norm() <= 1e-15 * reference.norm());
  Eigen::VectorXd full(n);
  basis.regressors(x, full);
  // Each left-out entry is below 1e-12 of the largest, and leaving them out raises the kept
  // ones through the normalization by as little: 1e-12 relative to the largest entry, with the
  // two sides' kernels just below the cutoff both counted.
  CHECK((row - full).cwiseAbs().maxCoeff() <= 2e-12 * full.cwiseAbs().maxCoeff());
  CHECK(row.sum() == Approx(x).epsilon(1e-14));
}

}  // namespace

TEST_CASE("active_regressors equal the full regressors to 1e-12 relative", "[dmp]") {
  for (const int n : {2, 3, 10, 50, 200}) {
    for (const double alpha_x : {0.5, 2.0, 8.0}) {
      const cdmp::Basis basis(n, alpha_x);
      // Inside the centers, on them, just beside them, and far outside (x > 1, x -> 0).
      std::vector<double> xs = {1.5, 1.0, 1e-3, 1e-6, 0.0};
      for (int k = 0; k <= 400; ++k) xs.push_back(1.0 - (1.0 - std::exp(-alpha_x)) * k / 400.0);
      for (int i = 0; i < n; ++i) {
        const double c = basis.centers()(i);
        xs.insert(xs.end(), {c, std::nextafter(c, 0.0), std::nextafter(c, 2.0)});
      }
      for (const double x : xs) check_active(basis, x);
    }
  }
}

TEST_CASE("active_regressors keep the cutoff's kernels for any widths and for unsorted centers",
          "[dmp]") {
  // Decreasing centers with irregular widths: a wide kernel far from x can still count, which
  // the walk's width bound must not miss.
  Eigen::VectorXd centers(12);
  Eigen::VectorXd widths(12);
  for (int i = 0; i < 12; ++i) {
    centers(i) = 1.0 - 0.08 * i;
    widths(i) = (i % 4 == 0) ? 3.0 : 4e4 * (1 + i % 3);
  }
  const cdmp::Basis irregular(centers, widths);
  for (int k = 0; k <= 300; ++k) check_active(irregular, 1.2 - 1.4 * k / 300.0);
  // Centers out of order (a file may hold them so): every kernel is looked at.
  Eigen::VectorXd shuffled = cdmp::Basis(9, 2.0).centers();
  std::swap(shuffled(2), shuffled(6));
  const cdmp::Basis unsorted(shuffled, cdmp::Basis(9, 2.0).widths());
  for (int k = 0; k <= 300; ++k) check_active(unsorted, 1.1 - 1.1 * k / 300.0);
}

TEST_CASE("active_kernels from any hint are active_regressors before the normalization", "[dmp]") {
  // The hint only says where the search starts: a stale one (the previous phase, far away, out of
  // range) gives the same range and, scaled by x / sum, the same row as active_regressors.
  Eigen::VectorXd centers(12);
  Eigen::VectorXd widths(12);
  for (int i = 0; i < 12; ++i) {
    centers(i) = 1.0 - 0.08 * i;
    widths(i) = (i % 4 == 0) ? 3.0 : 4e4 * (1 + i % 3);
  }
  for (const cdmp::Basis& basis :
       {cdmp::Basis(50, 2.0), cdmp::Basis(7, 0.5), cdmp::Basis(centers, widths)}) {
    const Eigen::Index n = basis.size();
    Eigen::Index kept = 0;  // carried from one phase to the next, as a rollout does
    for (int k = 0; k <= 500; ++k) {
      const double x = 1.3 - 1.3 * k / 500.0;
      Eigen::VectorXd expected(n);
      const cdmp::Basis::KernelRange want = basis.active_regressors(x, expected);
      for (const Eigen::Index start : {Eigen::Index{-5}, Eigen::Index{0}, n / 2, n, n + 9, kept}) {
        Eigen::Index hint = start;
        Eigen::VectorXd psi = Eigen::VectorXd::Constant(n, NAN);
        double sum = 0.0;
        const cdmp::Basis::KernelRange got = basis.active_kernels(x, psi.data(), sum, hint);
        INFO("N " << n << ", x " << x << ", hint " << start);
        REQUIRE(got.first == want.first);
        REQUIRE(got.count == want.count);
        CHECK(sum >= 1.0);
        const Eigen::VectorXd row = psi.segment(got.first, got.count) * (x / sum);
        CHECK((row - expected.segment(want.first, want.count)).cwiseAbs().maxCoeff() == 0.0);
        if (start == kept) kept = hint;
      }
    }
  }
}

TEST_CASE(
    "the kernels of the AVX2 path are std::exp within 1.5 2^-52 relative, with the same zeros",
    "[dmp]") {
  // On a CPU without AVX2 + FMA both sides are the scalar code and must be equal; say which ran.
  INFO("AVX2 path: " << (cdmp::detail::gaussian_kernels_vectorized() ? "yes" : "no"));
  std::mt19937_64 rng(20161115);
  std::uniform_real_distribution<double> phase_of(-0.1, 1.3);
  double worst = 0.0;  // the largest error seen, in units of 2^-52 of the reference
  int checked = 0;
  for (const int n : {2, 5, 10, 50, 200}) {
    const cdmp::Basis basis(n, 2.0);
    // Three more places than a range can fill, marked: nothing past [0, count) may be written.
    constexpr double kUntouched = -12345.0;
    std::vector<double> fast(static_cast<std::size_t>(n) + 3);
    std::vector<double> reference(static_cast<std::size_t>(n));
    for (int trial = 0; trial < 4000; ++trial) {
      const double x = phase_of(rng);
      // Every range of kernels: lengths 1..n (lane tails of 1, 2 and 3) at every offset.
      const Eigen::Index count = 1 + trial % n;
      const Eigen::Index first = (trial / n) % (n - count + 1);
      const double* c = basis.centers().data() + first;
      const double* h = basis.widths().data() + first;
      std::fill(fast.begin(), fast.end(), kUntouched);
      const double sum = cdmp::detail::gaussian_kernels(c, h, x, count,
                                                        cdmp::Basis::kLogKernelCutoff, fast.data());
      for (std::size_t i = static_cast<std::size_t>(count); i < fast.size(); ++i) {
        if (fast[i] != kUntouched) FAIL("kernel " << i << " of " << count << " written");
      }
      const double sum_reference = cdmp::detail::gaussian_kernels_scalar(
          c, h, x, count, cdmp::Basis::kLogKernelCutoff, reference.data());
      CHECK(std::abs(sum - sum_reference) <=
            4.0 * static_cast<double>(count) * 0x1p-52 * sum_reference);
      for (Eigen::Index i = 0; i < count; ++i) {
        const double want = reference[static_cast<std::size_t>(i)];
        const double got = fast[static_cast<std::size_t>(i)];
        if (want == 0.0) {
          CHECK(got == 0.0);
          continue;
        }
        worst = std::max(worst, std::abs(got - want) / want / 0x1p-52);
        ++checked;
      }
    }
  }
  INFO("worst error " << worst << " x 2^-52 relative over " << checked << " kernels");
  CHECK(checked > 50000);
  CHECK(worst <= 1.5);
}

TEST_CASE("the kernels of a NaN or infinite phase are zeros, never NaN", "[dmp]") {
  const cdmp::Basis basis(10, 2.0);
  std::vector<double> psi(10, -1.0);
  for (const double x : {NAN, INFINITY, -INFINITY}) {
    const double sum =
        cdmp::detail::gaussian_kernels(basis.centers().data(), basis.widths().data(), x, 10,
                                       cdmp::Basis::kLogKernelCutoff, psi.data());
    CHECK(sum == 0.0);
    for (const double v : psi) CHECK(v == 0.0);
  }
}
