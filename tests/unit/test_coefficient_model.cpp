// Tests of cdmp/coefficient_model.hpp: the locally constant model is the kernel-weighted mean
// (Eqs. 28, 29), the locally linear one reproduces affine functions of the query, both sum to 1
// and carry no variance; the pooled fit of Eq. 22 recovers weights affine in the query, and with
// equal regression matrices it is the coefficients applied to the demos' own weights.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "cdmp/coefficient_model.hpp"
#include "cdmp/error.hpp"
#include "cdmp/lwr.hpp"

using cdmp::Quat;
using namespace cdmp::lwr;

namespace {

constexpr LocalModel kModels[] = {LocalModel::constant, LocalModel::linear};

std::vector<Neighbour> all_with_weights(const std::vector<double>& ks) {
  std::vector<Neighbour> out;
  for (std::size_t i = 0; i < ks.size(); ++i) {
    out.push_back(Neighbour{static_cast<Eigen::Index>(i), 0.0, ks[i]});
  }
  return out;
}

// The model's coefficients at s, with unit query scale and bandwidth h.
Coefficients coefficients_of(LocalModel model, const std::vector<Neighbour>& nb,
                             const Eigen::MatrixXd& queries, const Eigen::VectorXd& s,
                             double h = 1.0) {
  const Eigen::VectorXd scale = Eigen::VectorXd::Ones(queries.rows());
  return make_coefficient_model(model)->coefficients(LocalQuery{nb, queries, s, scale, h});
}

}  // namespace

TEST_CASE("locally constant coefficients are the kernel-weighted mean (Eqs. 28, 29)",
          "[coefficient_model]") {
  const std::vector<double> ks = {0.1, 0.7, 0.05, 0.4};
  const auto nb = all_with_weights(ks);
  Eigen::MatrixXd queries(1, 4);
  queries << 0.0, 1.0, 2.0, 3.0;
  const Coefficients c =
      coefficients_of(LocalModel::constant, nb, queries, Eigen::VectorXd::Constant(1, 1.2));
  REQUIRE(c.c.size() == 4);
  CHECK_FALSE(c.variance.has_value());
  CHECK(c.c.sum() == Approx(1.0).epsilon(1e-15));
  // Any quantity: sum c_i y_i is sum K_i y_i / sum K_i, written out here.
  const std::vector<double> ys = {3.0, -1.0, 8.0, 0.5};
  double estimate = 0.0, weighted = 0.0;
  for (std::size_t i = 0; i < ys.size(); ++i) {
    estimate += c.c(static_cast<Eigen::Index>(i)) * ys[i];
    weighted += ks[i] * ys[i];
  }
  CHECK(estimate == Approx(weighted / 1.25).epsilon(1e-14));
  CHECK_THROWS_AS(
      coefficients_of(LocalModel::constant, {}, queries, Eigen::VectorXd::Constant(1, 1.0)),
      cdmp::DataError);
}

TEST_CASE("locally linear coefficients reproduce affine functions, edges included",
          "[coefficient_model]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd queries(2, 12);
  for (Eigen::Index i = 0; i < queries.size(); ++i) queries.data()[i] = u(rng);
  const QueryIndex index(queries, Eigen::VectorXd());
  const Eigen::Vector2d b(3.0, -7.0);
  const double a = 0.4;
  for (const Eigen::Vector2d& s : {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.05, 0.95)}) {
    const auto nb = index.kernel_weights(s, 0.9);
    REQUIRE(nb.size() >= 3);
    const Coefficients c = coefficients_of(LocalModel::linear, nb, queries, s, 0.9);
    CHECK_FALSE(c.variance.has_value());
    double y = 0.0;
    for (std::size_t i = 0; i < nb.size(); ++i) {
      y += c.c(static_cast<Eigen::Index>(i)) * (a + b.dot(queries.col(nb[i].index)));
    }
    CHECK(c.c.sum() == Approx(1.0).epsilon(1e-12));
    CHECK(y == Approx(a + b.dot(s)).epsilon(1e-12));
    // The constant model does not: at the edge query it is biased by more than 0.1.
    const Coefficients k = coefficients_of(LocalModel::constant, nb, queries, s, 0.9);
    double yk = 0.0;
    for (std::size_t i = 0; i < nb.size(); ++i) {
      yk += k.c(static_cast<Eigen::Index>(i)) * (a + b.dot(queries.col(nb[i].index)));
    }
    if (s(0) < 0.1) CHECK(std::abs(yk - (a + b.dot(s))) > 0.1);
  }
}

TEST_CASE("locally linear regression refuses too few or degenerate neighbours",
          "[coefficient_model]") {
  Eigen::MatrixXd queries(2, 3);
  queries << 0.0, 1.0, 2.0,  //
      0.0, 1.0, 2.0;         // all on one line of the 2-D query space
  const auto nb = all_with_weights({0.3, 0.4, 0.3});
  const Eigen::Vector2d s(1.0, 0.5);
  CHECK_THROWS_AS(coefficients_of(LocalModel::linear, nb, queries, s), cdmp::DataError);
  const std::vector<Neighbour> two(nb.begin(), nb.begin() + 2);
  CHECK_THROWS_WITH(coefficients_of(LocalModel::linear, two, queries, s),
                    Catch::Contains("needs at least 3 demos"));
  // The constant model needs neither.
  CHECK(coefficients_of(LocalModel::constant, two, queries, s).c.sum() == Approx(1.0));
}

TEST_CASE("pooled fit of Eq. 22 recovers weights affine in the query", "[coefficient_model]") {
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Index nbasis = 6, samples = 40, cols = 3;
  const Eigen::MatrixXd w0 = Eigen::MatrixXd::NullaryExpr(nbasis, cols, [&] { return g(rng); });
  const Eigen::MatrixXd w1 = Eigen::MatrixXd::NullaryExpr(nbasis, cols, [&] { return g(rng); });
  const std::vector<double> qs = {0.0, 1.0, 2.0, 3.0};
  std::vector<NormalEquations> eqs;
  Eigen::MatrixXd queries(1, 4);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    queries(0, static_cast<Eigen::Index>(i)) = qs[i];
    // Each demo has its own regression matrix (own phases), and targets of weights w0 + s w1.
    const Eigen::MatrixXd x =
        Eigen::MatrixXd::NullaryExpr(samples, nbasis, [&] { return std::abs(g(rng)); });
    const Eigen::MatrixXd y = x * (w0 + qs[i] * w1);
    eqs.push_back(NormalEquations{x.transpose() * x, x.transpose() * y});
  }
  const Eigen::VectorXd s = Eigen::VectorXd::Constant(1, 0.2);
  const Eigen::VectorXd scale = Eigen::VectorXd::Ones(1);
  const double h = 4.0;  // near the edge, four neighbours of different weights
  const QueryIndex index(queries, Eigen::VectorXd());
  const auto nb = index.kernel_weights(s, h);
  REQUIRE(nb.size() == 4);
  std::vector<const NormalEquations*> demos;
  for (const Neighbour& n : nb) demos.push_back(&eqs[static_cast<std::size_t>(n.index)]);
  const LocalQuery local{nb, queries, s, scale, h};
  const Eigen::MatrixXd truth = w0 + s(0) * w1;
  const Eigen::MatrixXd linear =
      make_coefficient_model(LocalModel::linear)->pooled_fit(local, demos);
  CHECK((linear - truth).cwiseAbs().maxCoeff() < 1e-10);
  // The locally constant model is biased at the edge: it must not reproduce the truth.
  const Eigen::MatrixXd constant =
      make_coefficient_model(LocalModel::constant)->pooled_fit(local, demos);
  CHECK((constant - truth).cwiseAbs().maxCoeff() > 0.1);
  // A single demo with a rank-deficient regression matrix is singular.
  NormalEquations flat{Eigen::MatrixXd::Zero(nbasis, nbasis), Eigen::MatrixXd::Zero(nbasis, cols)};
  CHECK_THROWS_AS(pooled_least_squares({&flat}, {1.0}, {Eigen::VectorXd::Ones(1)}),
                  cdmp::NumericalError);
}

TEST_CASE(
    "with equal regression matrices the pooled fit is the coefficients applied to the "
    "demos' weights",
    "[coefficient_model]") {
  // Then Eq. 22's normal equations are (sum_i K_i z_i z_i^T) kron G, and the estimate at the
  // query is sum_i c_i W_i with W_i = G^-1 R_i each demo's own weights: the same coefficients
  // as every other regressed quantity.
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Index nbasis = 5, dims = 2, count = 7;
  const Eigen::MatrixXd x = Eigen::MatrixXd::NullaryExpr(30, nbasis, [&] { return g(rng); });
  const Eigen::MatrixXd gram = x.transpose() * x;
  Eigen::MatrixXd queries(dims, count);
  std::vector<Eigen::MatrixXd> ws;
  std::vector<NormalEquations> eqs;
  for (Eigen::Index i = 0; i < count; ++i) {
    queries.col(i) = Eigen::Vector2d(g(rng), g(rng));
    ws.push_back(Eigen::MatrixXd::NullaryExpr(nbasis, 3, [&] { return g(rng); }));
    eqs.push_back(NormalEquations{gram, gram * ws.back()});
  }
  const Eigen::Vector2d s(0.3, -0.2);
  const Eigen::Vector2d scale(0.5, 2.0);
  const QueryIndex index(queries, scale);
  const double h = 10.0;
  const auto nb = index.kernel_weights(s, h);
  REQUIRE(nb.size() == static_cast<std::size_t>(count));
  std::vector<const NormalEquations*> demos;
  for (const Neighbour& n : nb) demos.push_back(&eqs[static_cast<std::size_t>(n.index)]);
  const LocalQuery local{nb, queries, s, scale, h};
  for (const LocalModel model : kModels) {
    const auto m = make_coefficient_model(model);
    const Eigen::VectorXd c = m->coefficients(local).c;
    Eigen::MatrixXd combined = Eigen::MatrixXd::Zero(nbasis, 3);
    for (std::size_t i = 0; i < nb.size(); ++i) {
      combined += c(static_cast<Eigen::Index>(i)) * ws[static_cast<std::size_t>(nb[i].index)];
    }
    INFO("model " << static_cast<int>(model));
    CHECK((m->pooled_fit(local, demos) - combined).cwiseAbs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("the linear model's coefficients make the mean on S^3 reproduce a geodesic",
          "[coefficient_model]") {
  // q(s) = exp(s v) q0 is "affine in s" on S^3; the locally linear mean reproduces it exactly at
  // an edge query where the locally constant one is biased.
  const Quat q0 = cdmp::from_rotation_vector(0.4 * Eigen::Vector3d(1.0, 0.0, 1.0).normalized());
  const Eigen::Vector3d v(0.02, -0.05, 0.03);
  Eigen::MatrixXd queries(1, 5);
  std::vector<Quat> qs;
  for (int i = 0; i < 5; ++i) {
    queries(0, i) = 2.0 * i;
    qs.push_back(cdmp::qexp(queries(0, i) * v) * q0);
  }
  const QueryIndex index(queries, Eigen::VectorXd());
  const Eigen::VectorXd s = Eigen::VectorXd::Constant(1, 0.5);
  const auto nb = index.kernel_weights(s, 6.0);
  std::vector<Quat> near;
  std::vector<std::string> names;
  for (const auto& n : nb) {
    near.push_back(qs[static_cast<std::size_t>(n.index)]);
    names.push_back("demo_" + std::to_string(n.index));
  }
  const Quat truth = cdmp::qexp(0.5 * v) * q0;
  const Quat linear = sphere_mean(near, coefficients_of(LocalModel::linear, nb, queries, s, 6.0).c,
                                  MeanOptions{}, "goal orientation", names);
  CHECK(cdmp::distance(linear, truth) < 1e-13);
  const Quat constant =
      sphere_mean(near, coefficients_of(LocalModel::constant, nb, queries, s, 6.0).c, MeanOptions{},
                  "goal orientation", names);
  CHECK(cdmp::distance(constant, truth) > 0.05);
}
