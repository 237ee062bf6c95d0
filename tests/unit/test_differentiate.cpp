// Finite differences on non-uniform grids and angular derivatives from quaternions.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "dmp_test_support.hpp"

using cdmp::MatrixX3;
using cdmp::Quat;

namespace {

// x written with 10 significant digits, as the data/robotasks recordings are.
std::string fmt_g10(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", x);
  return text;
}

// Observed order of convergence between grids of count and 2 count - 1 samples.
double observed_order(const std::function<double(Eigen::Index)>& error_at, Eigen::Index count) {
  return std::log2(error_at(count) / error_at(2 * count - 1));
}

}  // namespace

TEST_CASE("stencil weights are exact on polynomials of the stencil's degree", "[differentiate]") {
  Eigen::VectorXd xs(4);
  xs << 0.0, 0.3, 1.1, 1.5;  // unequal steps
  const auto f = [](double x) { return 1.0 + 2.0 * x - x * x + 0.5 * x * x * x; };
  const auto df = [](double x) { return 2.0 - 2.0 * x + 1.5 * x * x; };
  const auto ddf = [](double x) { return -2.0 + 3.0 * x; };
  Eigen::VectorXd values(4);
  for (int k = 0; k < 4; ++k) values(k) = f(xs(k));
  Eigen::VectorXd w(4);
  for (const double z : {0.0, 0.4, 1.5}) {
    cdmp::stencil_weights(z, xs, 1, w);
    CHECK(w.dot(values) == Approx(df(z)).margin(1e-12));
    cdmp::stencil_weights(z, xs, 2, w);
    CHECK(w.dot(values) == Approx(ddf(z)).margin(1e-12));
    cdmp::stencil_weights(z, xs, 0, w);
    CHECK(w.dot(values) == Approx(f(z)).margin(1e-12));
  }
  CHECK_THROWS_AS(cdmp::stencil_weights(0.0, xs, 4, w), cdmp::UsageError);
}

TEST_CASE("on a uniform grid the central first derivative is the symmetric difference",
          "[differentiate]") {
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(11, 0.0, 1.0);
  MatrixX3 ys(11, 3);
  for (Eigen::Index j = 0; j < 11; ++j)
    ys.row(j) << std::exp(ts(j)), ts(j) * ts(j), std::sin(ts(j));
  const MatrixX3 d1 = cdmp::first_derivative(ts, ys);
  const MatrixX3 d2 = cdmp::second_derivative(ts, ys);
  const double h = 0.1;
  for (Eigen::Index j = 1; j < 10; ++j) {
    const Eigen::RowVector3d central = (ys.row(j + 1) - ys.row(j - 1)) / (2.0 * h);
    CHECK((d1.row(j) - central).norm() < 1e-12);
  }
  // The quadratic column is differentiated exactly, ends included.
  for (Eigen::Index j = 0; j < 11; ++j) {
    CHECK(d1(j, 1) == Approx(2.0 * ts(j)).margin(1e-12));
    CHECK(d2(j, 1) == Approx(2.0).margin(1e-10));
  }
}

TEST_CASE("linear derivatives converge at second order on a jittered grid", "[differentiate]") {
  const auto first_error = [](Eigen::Index count) {
    const cdmp::Trajectory truth =
        cdmp::test::analytic_movement(cdmp::test::jittered_grid(0.0, 2.0, count));
    return cdmp::test::max_row_error(cdmp::first_derivative(truth.ts, truth.ps), *truth.vs);
  };
  const auto second_error = [](Eigen::Index count) {
    const cdmp::Trajectory truth =
        cdmp::test::analytic_movement(cdmp::test::jittered_grid(0.0, 2.0, count));
    return cdmp::test::max_row_error(cdmp::second_derivative(truth.ts, truth.ps), *truth.as);
  };
  const double order1 = observed_order(first_error, 101);
  const double order2 = observed_order(second_error, 101);
  INFO("first derivative order " << order1 << ", second derivative order " << order2);
  CHECK(order1 > 1.8);
  CHECK(order1 < 2.5);  // the ends are one-sided three-point: exactly second order
  CHECK(order2 > 1.8);
  CHECK(first_error(201) < 1e-3);
  CHECK(second_error(201) < 1e-2);
}

TEST_CASE("angular velocity and acceleration converge at second order on a jittered grid",
          "[differentiate]") {
  const auto errors = [](Eigen::Index count) {
    const cdmp::Trajectory truth =
        cdmp::test::analytic_movement(cdmp::test::jittered_grid(0.0, 2.0, count));
    const cdmp::AngularDerivatives d = cdmp::angular_derivatives(truth.ts, truth.qs);
    return std::make_pair(cdmp::test::max_row_error(d.omegas_world, *truth.omegas_world),
                          cdmp::test::max_row_error(d.domegas_world, *truth.domegas_world));
  };
  const auto [w1, dw1] = errors(101);
  const auto [w2, dw2] = errors(201);
  INFO("omega errors " << w1 << " -> " << w2 << ", domega errors " << dw1 << " -> " << dw2);
  CHECK(std::log2(w1 / w2) > 1.8);
  CHECK(std::log2(w1 / w2) < 2.5);
  CHECK(std::log2(dw1 / dw2) > 1.8);
  CHECK(w2 < 1e-3);
  CHECK(dw2 < 1e-2);
}

TEST_CASE("angular derivatives do not depend on the quaternions' signs", "[differentiate]") {
  const cdmp::Trajectory truth =
      cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(40, 0.0, 1.0));
  std::vector<Quat> flipped = truth.qs;
  for (std::size_t j = 0; j < flipped.size(); j += 3) flipped[j].coeffs() = -flipped[j].coeffs();
  const cdmp::AngularDerivatives a = cdmp::angular_derivatives(truth.ts, truth.qs);
  const cdmp::AngularDerivatives b = cdmp::angular_derivatives(truth.ts, flipped);
  CHECK(cdmp::test::max_row_error(a.omegas_world, b.omegas_world) < 1e-12);
  CHECK(cdmp::test::max_row_error(a.domegas_world, b.domegas_world) < 1e-9);
}

TEST_CASE("differentiation rejects too few samples and non-increasing time", "[differentiate]") {
  Eigen::VectorXd ts(3);
  ts << 0.0, 0.1, 0.2;
  const MatrixX3 ys = MatrixX3::Zero(3, 3);
  CHECK_NOTHROW(cdmp::first_derivative(ts, ys));
  CHECK_THROWS_AS(cdmp::second_derivative(ts, ys), cdmp::DataError);
  CHECK_THROWS_AS(cdmp::first_derivative(ts.head(2), ys.topRows(2)), cdmp::DataError);
  CHECK_THROWS_AS(cdmp::first_derivative(ts, MatrixX3::Zero(4, 3)), cdmp::DataError);
  ts(2) = 0.1;
  CHECK_THROWS_AS(cdmp::first_derivative(ts, ys), cdmp::DataError);
  const std::vector<Quat> qs(3, cdmp::quat_identity());
  CHECK_THROWS_AS(cdmp::angular_derivatives(ts, qs), cdmp::DataError);
}

TEST_CASE("uniform stencils agree with angular_derivatives, and hold the last sample after it",
          "[differentiate]") {
  const Eigen::Index held = 60, count = 90;
  const double dt = 0.02;
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(count, 0.0, dt * (count - 1));
  const cdmp::Trajectory truth = cdmp::test::analytic_movement(ts.head(held));
  // The reference: the samples held at the last one, as an explicit trajectory.
  std::vector<Quat> padded = truth.qs;
  padded.resize(static_cast<std::size_t>(count), truth.qs.back());
  const cdmp::AngularDerivatives reference = cdmp::angular_derivatives(ts, padded);
  const cdmp::UniformAngularStencils stencils(count, dt);
  CHECK(stencils.size() == count);
  MatrixX3 omegas(count, 3), domegas(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    Eigen::Vector3d omega, domega;
    stencils.at(truth.qs, j, omega, domega);
    omegas.row(j) = omega.transpose();
    domegas.row(j) = domega.transpose();
  }
  // Weights from the nominal grid against weights from the rounded time stamps.
  CHECK(cdmp::test::max_row_error(omegas, reference.omegas_world) < 1e-12);
  CHECK(cdmp::test::max_row_error(domegas, reference.domegas_world) < 1e-9);
  // Samples whose stencils (5 centred points) lie wholly in the stretch at rest are at rest.
  CHECK_FALSE(stencils.at_rest(held + 1, held));
  CHECK(stencils.at_rest(held + 2, held));
  CHECK(stencils.at_rest(count - 3, held));
  CHECK_FALSE(stencils.at_rest(count - 2, held));  // an end stencil: other weights
  CHECK(omegas.row(held + 2).norm() < 1e-12);
  CHECK(domegas.row(count - 3).norm() < 1e-9);
  CHECK_THROWS_AS(cdmp::UniformAngularStencils(3, dt), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::UniformAngularStencils(10, 0.0), cdmp::UsageError);
}

namespace {

// The reference of first_derivative and second_derivative with every sample's own weights from
// its time stamps (stencil_weights), as on an uneven grid.
MatrixX3 per_sample_derivative(const Eigen::VectorXd& ts, const MatrixX3& ys, int order) {
  const Eigen::Index count = ts.size();
  MatrixX3 out(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const bool inner = j >= 2 && j + 2 < count;
    const Eigen::Index points = order == 1 ? 3 : (inner ? 5 : 4);
    const Eigen::Index lo = std::clamp<Eigen::Index>(j - points / 2, 0, count - points);
    Eigen::VectorXd w(points);
    cdmp::stencil_weights(ts(j), ts.segment(lo, points), order, w);
    out.row(j) = w.transpose() * ys.middleRows(lo, points);
  }
  return out;
}

}  // namespace

TEST_CASE("stamps on an even grid up to their rounding are evenly spaced; jitter is not",
          "[differentiate]") {
  const Eigen::Index count = 1000;
  const Eigen::VectorXd exact = Eigen::VectorXd::LinSpaced(count, 0.25, 0.25 + 0.002 * 999);
  Eigen::VectorXd written = exact, jittered = exact;
  for (Eigen::Index j = 0; j < count; ++j) {
    written(j) = std::stod(fmt_g10(exact(j)));
    jittered(j) += 0.002 * 1e-3 * std::sin(0.7 * static_cast<double>(j));
  }
  CHECK(cdmp::evenly_spaced(exact));
  CHECK(cdmp::evenly_spaced(written));
  CHECK_FALSE(cdmp::evenly_spaced(jittered));
  // The derivatives on the written stamps (the even grid's weights) against every sample's own
  // weights from those stamps: the same to the stamps' rounding.
  const cdmp::Trajectory truth = cdmp::test::analytic_movement(written);
  for (const int order : {1, 2}) {
    const MatrixX3 got = order == 1 ? cdmp::first_derivative(written, truth.ps)
                                    : cdmp::second_derivative(written, truth.ps);
    const MatrixX3 reference = per_sample_derivative(written, truth.ps, order);
    const double scale = reference.rowwise().norm().maxCoeff();
    INFO("order " << order << ", scale " << scale);
    CHECK(cdmp::test::max_row_error(got, reference) <= 1e-6 * scale);
  }
  // On the jittered stamps each sample has its own weights: a quadratic's derivatives are exact.
  MatrixX3 quadratic(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const double t = jittered(j);
    quadratic.row(j) << t * t, 3.0 * t, 1.0 - t * t;
  }
  const MatrixX3 d1 = cdmp::first_derivative(jittered, quadratic);
  const MatrixX3 d2 = cdmp::second_derivative(jittered, quadratic);
  for (Eigen::Index j = 0; j < count; ++j) {
    CHECK(d1(j, 0) == Approx(2.0 * jittered(j)).margin(1e-8));
    CHECK(d2(j, 2) == Approx(-2.0).margin(1e-5));
  }
}

TEST_CASE("angular derivatives on an even grid agree with every sample's own weights",
          "[differentiate]") {
  const Eigen::Index count = 400;
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(count, 0.0, 0.01 * 399);
  const cdmp::Trajectory truth = cdmp::test::analytic_movement(ts);
  const cdmp::AngularDerivatives got = cdmp::angular_derivatives(ts, truth.qs);
  // The reference by hand: rotation vectors in the chart of each sample, differentiated with
  // the sample's own weights.
  MatrixX3 omegas(count, 3), domegas(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    MatrixX3 rs(count, 3);
    for (Eigen::Index k = 0; k < count; ++k) {
      rs.row(k) =
          cdmp::rotation_vector(cdmp::qmul(truth.qs[static_cast<std::size_t>(k)],
                                           cdmp::qconj(truth.qs[static_cast<std::size_t>(j)])))
              .transpose();
    }
    const Eigen::Index lo1 = std::clamp<Eigen::Index>(j - 1, 0, count - 3);
    const bool inner = j >= 2 && j + 2 < count;
    const Eigen::Index points = inner ? 5 : 4;
    const Eigen::Index lo2 = std::clamp<Eigen::Index>(j - points / 2, 0, count - points);
    Eigen::VectorXd w1(3), w2(points);
    cdmp::stencil_weights(ts(j), ts.segment(lo1, 3), 1, w1);
    cdmp::stencil_weights(ts(j), ts.segment(lo2, points), 2, w2);
    omegas.row(j) = w1.transpose() * rs.middleRows(lo1, 3);
    domegas.row(j) = w2.transpose() * rs.middleRows(lo2, points);
  }
  CHECK(cdmp::test::max_row_error(got.omegas_world, omegas) < 1e-9);
  CHECK(cdmp::test::max_row_error(got.domegas_world, domegas) < 1e-6);
}
