// Phase (Eq. 3) and basis (Eqs. 4, 5, 25).
#include <catch2/catch.hpp>
#include <cmath>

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
