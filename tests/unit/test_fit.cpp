// Fitting: phases (Eq. 20), forcing targets, the weighted least-squares solver (Eqs. 22, 25).
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "cdmp/fit.hpp"
#include "dmp_test_support.hpp"

using cdmp::MatrixX3;
using cdmp::Quat;

namespace {

// A movement the unforced DMP produces exactly: the critically damped approach
// y(t) = g + (y0 - g + (v0 + lambda (y0 - g)) t) e^{-lambda t}, lambda = alpha_z / (2 tau)
// (beta_z = alpha_z / 4), per axis for position and along a fixed axis for the rotation angle.
// Its forcing targets are zero.
cdmp::Trajectory unforced_movement(double tau, const cdmp::DmpConstants& k, Eigen::Index count) {
  const double lambda = k.alpha_z / (2.0 * tau);
  const Eigen::Vector3d g(0.3, -0.1, 0.2);
  const Eigen::Vector3d y0(0.0, 0.1, -0.2);
  const Eigen::Vector3d v0(0.5, 0.0, -0.3);
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, 2.0, 2.0).normalized();
  const Quat qg = cdmp::quat_wxyz(0.6, 0.0, 0.8, 0.0);
  const double theta0 = -1.2;  // start angle relative to the goal, rad
  const double dtheta0 = 0.4;
  cdmp::Trajectory traj;
  traj.name = "unforced";
  traj.ts = Eigen::VectorXd::LinSpaced(count, 0.0, tau);
  traj.ps.resize(count, 3);
  MatrixX3 vs(count, 3), as(count, 3), omegas(count, 3), domegas(count, 3);
  const auto approach = [lambda](double e0, double de0, double t, double& e, double& de,
                                 double& dde) {
    const double c = de0 + lambda * e0;
    const double decay = std::exp(-lambda * t);
    e = (e0 + c * t) * decay;
    de = (c - lambda * (e0 + c * t)) * decay;
    dde = (-2.0 * lambda * c + lambda * lambda * (e0 + c * t)) * decay;
  };
  for (Eigen::Index j = 0; j < count; ++j) {
    const double t = traj.ts(j);
    for (int c = 0; c < 3; ++c) {
      double e, de, dde;
      approach(y0(c) - g(c), v0(c), t, e, de, dde);
      traj.ps(j, c) = g(c) + e;
      vs(j, c) = de;
      as(j, c) = dde;
    }
    double e, de, dde;
    approach(theta0, dtheta0, t, e, de, dde);
    traj.qs.push_back(cdmp::qmul(cdmp::from_rotation_vector(e * n), qg));
    omegas.row(j) = (de * n).transpose();
    domegas.row(j) = (dde * n).transpose();
  }
  traj.vs = vs;
  traj.as = as;
  traj.omegas_world = omegas;
  traj.domegas_world = domegas;
  return traj;
}

// The regression matrix of Eq. 25 built densely from Basis::regressors.
Eigen::MatrixXd regression_matrix(const Eigen::VectorXd& phases, const cdmp::Basis& basis) {
  Eigen::MatrixXd x(phases.size(), basis.size());
  Eigen::VectorXd row(basis.size());
  for (Eigen::Index j = 0; j < phases.size(); ++j) {
    basis.regressors(phases(j), row);
    x.row(j) = row.transpose();
  }
  return x;
}

}  // namespace

TEST_CASE("sample phases follow Eq. 20 from the first time stamp", "[fit]") {
  Eigen::VectorXd ts(3);
  ts << 0.5, 1.0, 2.5;
  const Eigen::VectorXd xs = cdmp::sample_phases(ts, 2.0, 2.0);
  CHECK(xs(0) == 1.0);
  CHECK(xs(1) == Approx(std::exp(-0.5)).epsilon(1e-15));
  CHECK(xs(2) == Approx(std::exp(-2.0)).epsilon(1e-15));
}

TEST_CASE("an unforced DMP movement has zero forcing targets and fits zero weights", "[fit]") {
  const cdmp::DmpConstants k;
  const double tau = 1.5;
  const cdmp::Trajectory demo = unforced_movement(tau, k, 1501);
  const Eigen::Vector3d g = demo.ps.row(demo.size() - 1).transpose();
  const MatrixX3 fp = cdmp::position_forcing_targets(demo, tau, g, k);
  // The last sample is within e^-24 of the attractor's goal; the exact check uses the true goal.
  const Eigen::Vector3d g_true(0.3, -0.1, 0.2);
  CHECK(cdmp::position_forcing_targets(demo, tau, g_true, k).cwiseAbs().maxCoeff() < 1e-10);
  const Quat qg = cdmp::quat_wxyz(0.6, 0.0, 0.8, 0.0);
  CHECK(cdmp::orientation_forcing_targets(demo, tau, qg, k).cwiseAbs().maxCoeff() < 1e-10);
  // The sign of the goal does not matter (qlog_short).
  Quat minus_qg = qg;
  minus_qg.coeffs() = -minus_qg.coeffs();
  CHECK(cdmp::orientation_forcing_targets(demo, tau, minus_qg, k).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(fp.allFinite());
}

TEST_CASE("solve_weights recovers known weights and equals the dense weighted solution", "[fit]") {
  const cdmp::Basis basis(30, 2.0);
  const Eigen::VectorXd ts = cdmp::test::jittered_grid(0.0, 1.0, 400);
  const Eigen::VectorXd phases = cdmp::sample_phases(ts, 1.0, 2.0);
  const Eigen::MatrixXd x = regression_matrix(phases, basis);
  MatrixX3 w_true(30, 3);
  for (int i = 0; i < 30; ++i) w_true.row(i) << std::sin(0.3 * i), std::cos(0.2 * i), 0.01 * i * i;
  const MatrixX3 exact = x * w_true;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(phases.size());
  const MatrixX3 w = cdmp::solve_weights(phases, exact, ones, basis, 0.0);
  CHECK((w - w_true).norm() < 1e-6 * w_true.norm());

  // Inconsistent targets with unequal sample weights, against the dense normal equations.
  MatrixX3 targets(phases.size(), 3);
  for (Eigen::Index j = 0; j < phases.size(); ++j) {
    targets.row(j) << std::sin(7.0 * ts(j)), ts(j) * ts(j), std::exp(-3.0 * ts(j));
  }
  Eigen::VectorXd s(phases.size());
  for (Eigen::Index j = 0; j < s.size(); ++j) s(j) = 0.5 + static_cast<double>(j % 3);
  const Eigen::MatrixXd normal = x.transpose() * s.asDiagonal() * x;
  const Eigen::MatrixXd dense = normal.ldlt().solve(x.transpose() * s.asDiagonal() * targets);
  const MatrixX3 banded = cdmp::solve_weights(phases, targets, s, basis, 0.0);
  CHECK((banded - dense).norm() < 1e-8 * dense.norm());

  // Ridge: lambda = ridge * trace / N, so scaling all sample weights leaves the solution as it is.
  const MatrixX3 r1 = cdmp::solve_weights(phases, targets, s, basis, 1e-3);
  const MatrixX3 r2 = cdmp::solve_weights(phases, targets, 10.0 * s, basis, 1e-3);
  CHECK((r1 - r2).norm() < 1e-10 * r1.norm());
  const double lambda = 1e-3 * normal.trace() / 30.0;
  const Eigen::MatrixXd ridge_dense = (normal + lambda * Eigen::MatrixXd::Identity(30, 30))
                                          .ldlt()
                                          .solve(x.transpose() * s.asDiagonal() * targets);
  CHECK((r1 - ridge_dense).norm() < 1e-10 * ridge_dense.norm());
  CHECK(r1.norm() < banded.norm());
}

TEST_CASE("solve_weights rejects bad input and singular problems", "[fit]") {
  const cdmp::Basis basis(50, 2.0);
  const Eigen::VectorXd phases =
      cdmp::sample_phases(Eigen::VectorXd::LinSpaced(10, 0.0, 1.0), 1.0, 2.0);
  const MatrixX3 targets = MatrixX3::Ones(10, 3);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(10);
  CHECK_THROWS_AS(cdmp::solve_weights(phases, targets, ones, basis, 0.0), cdmp::NumericalError);
  CHECK_NOTHROW(cdmp::solve_weights(phases, targets, ones, basis, 1e-6));
  CHECK_THROWS_AS(cdmp::solve_weights(phases, targets.topRows(9), ones, basis, 0.0),
                  cdmp::UsageError);
  Eigen::VectorXd negative = ones;
  negative(3) = -1.0;
  CHECK_THROWS_AS(cdmp::solve_weights(phases, targets, negative, basis, 1e-6), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::solve_weights(phases, targets, ones, basis, -1.0), cdmp::UsageError);
}

TEST_CASE("fit takes tau, start, goal and start velocities from the demo", "[fit]") {
  const cdmp::DmpConstants k;
  cdmp::Trajectory demo = unforced_movement(1.5, k, 1501);
  // Flip some signs: the fit makes the trajectory sign-continuous before taking the goal.
  for (std::size_t j = 5; j < demo.qs.size(); j += 7) demo.qs[j].coeffs() = -demo.qs[j].coeffs();
  demo.qs.back().coeffs() = -demo.qs.back().coeffs();
  demo.query = Eigen::VectorXd::Constant(1, 4.0);
  cdmp::FitReport report;
  const cdmp::CartesianDmp dmp = cdmp::fit(demo, cdmp::FitOptions{}, &report);
  CHECK(dmp.name == "unforced");
  CHECK(dmp.query == demo.query);
  CHECK(dmp.tau == Approx(1.5).epsilon(1e-15));
  CHECK(dmp.p0 == demo.ps.row(0).transpose());
  CHECK(dmp.goal_p == demo.ps.row(demo.size() - 1).transpose());
  CHECK(dmp.v0 == demo.vs->row(0).transpose());  // recorded derivatives are used
  CHECK(dmp.omega0_world == demo.omegas_world->row(0).transpose());
  CHECK(dmp.q0.coeffs() == demo.qs.front().coeffs());
  CHECK(cdmp::distance(dmp.goal_o, demo.qs.back()) < 1e-15);
  CHECK(cdmp::qdot(dmp.goal_o, demo.qs.front()) > 0.0);  // continuous with the trajectory
  REQUIRE(dmp.weights_p.rows() == 50);
  REQUIRE(dmp.weights_o.rows() == 50);
  // The goal is the last sample, not the attractor's true goal, so the targets are
  // alpha_z beta_z (g_true - g_last): small and smooth, and fitted well.
  CHECK(report.max_position < 1e-6);
  CHECK(report.max_orientation < 1e-6);
}

TEST_CASE("prepare_demo estimates derivatives close to the analytic ones", "[fit]") {
  const cdmp::Trajectory truth =
      cdmp::test::analytic_movement(cdmp::test::jittered_grid(0.0, 2.0, 801));
  cdmp::FitOptions options;
  options.use_recorded_derivatives = false;
  options.smoothing.enabled = false;
  const cdmp::Trajectory estimated = cdmp::prepare_demo(truth, options);
  CHECK(cdmp::test::max_row_error(*estimated.vs, *truth.vs) < 1e-4);
  CHECK(cdmp::test::max_row_error(*estimated.as, *truth.as) < 1e-2);
  CHECK(cdmp::test::max_row_error(*estimated.omegas_world, *truth.omegas_world) < 1e-4);
  CHECK(cdmp::test::max_row_error(*estimated.domegas_world, *truth.domegas_world) < 1e-2);
  options.use_recorded_derivatives = true;
  const cdmp::Trajectory recorded = cdmp::prepare_demo(truth, options);
  CHECK(*recorded.vs == *truth.vs);
  CHECK(*recorded.domegas_world == *truth.domegas_world);
}

TEST_CASE("fit rejects a demo with too few samples, naming it", "[fit]") {
  cdmp::Trajectory demo = cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(3, 0.0, 1.0));
  demo.name = "demo_07";
  try {
    cdmp::fit(demo, cdmp::FitOptions{});
    FAIL("no error");
  } catch (const cdmp::DataError& e) {
    CHECK(std::string(e.what()).find("demo_07") == 0);
  }
  cdmp::FitOptions bad;
  bad.ridge = -1.0;
  CHECK_THROWS_AS(
      cdmp::fit(cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(10, 0.0, 1.0)), bad),
      cdmp::UsageError);
}

TEST_CASE("fit solves position and orientation with one normal matrix, as solve_weights does",
          "[fit]") {
  const cdmp::Trajectory demo =
      cdmp::test::analytic_movement(cdmp::test::jittered_grid(0.0, 2.0, 801));
  for (const double ridge : {0.0, 1e-6}) {
    cdmp::FitOptions options;
    options.ridge = ridge;
    options.n_basis = 30;
    const cdmp::CartesianDmp dmp = cdmp::fit(demo, options);
    // The same problem solved per target set with the public pieces.
    const cdmp::Trajectory prepared = cdmp::prepare_demo(demo, options);
    const Eigen::VectorXd phases =
        cdmp::sample_phases(prepared.ts, dmp.tau, options.constants.alpha_x);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(prepared.size());
    const MatrixX3 wp = cdmp::solve_weights(
        phases, cdmp::position_forcing_targets(prepared, dmp.tau, dmp.goal_p, dmp.constants), ones,
        dmp.basis, ridge);
    const MatrixX3 wo = cdmp::solve_weights(
        phases, cdmp::orientation_forcing_targets(prepared, dmp.tau, dmp.goal_o, dmp.constants),
        ones, dmp.basis, ridge);
    CHECK((dmp.weights_p - wp).norm() <= 1e-12 * wp.norm());
    CHECK((dmp.weights_o - wo).norm() <= 1e-12 * wo.norm());
  }
}

TEST_CASE("fit reports estimated derivatives that overflow as a data error naming demo and sample",
          "[fit]") {
  // Positions near the largest double are valid data, but their differences overflow: the fit
  // must say so (a DataError the tools place in the file) instead of calling the least-squares
  // problem singular.
  const auto overflowing = [](bool alternate) {
    cdmp::Trajectory demo = cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(40, 0.0, 2.0));
    demo.name = "demo_03";
    demo.vs.reset();
    demo.as.reset();
    for (Eigen::Index j = 0; j < demo.size(); ++j) {
      demo.ps.row(j).setConstant(alternate ? (j % 2 == 0 ? 1e308 : -1e308) : 0.0);
    }
    if (!alternate) demo.ps(17, 1) = 1e308;
    return demo;
  };
  for (const bool alternate : {true, false}) {
    for (const bool smoothing : {true, false}) {
      cdmp::FitOptions options;
      options.smoothing.enabled = smoothing;
      INFO("alternating " << alternate << ", smoothing " << smoothing);
      try {
        cdmp::fit(overflowing(alternate), options);
        FAIL("no error");
      } catch (const cdmp::DataError& e) {
        const std::string what = e.what();
        CHECK(e.where() == "demo_03");
        CHECK(what.rfind("demo_03: position velocities/accelerations overflow (not finite) at "
                         "sample ",
                         0) == 0);
        CHECK(what.find(": positions too large to differentiate") != std::string::npos);
        CHECK(what.find("(t = ") != std::string::npos);
      }
    }
  }
  // Recorded derivatives that are not finite are named as recorded ones.
  cdmp::Trajectory recorded =
      cdmp::test::analytic_movement(Eigen::VectorXd::LinSpaced(40, 0.0, 2.0));
  (*recorded.as)(5, 2) = INFINITY;
  try {
    cdmp::fit(recorded, cdmp::FitOptions{});
    FAIL("no error");
  } catch (const cdmp::DataError& e) {
    CHECK(std::string(e.what()).find("recorded velocities/accelerations are not finite at sample "
                                     "5 (t = ") != std::string::npos);
  }
}

TEST_CASE("fit_orientation is the batch fit of its samples with the last one held", "[fit]") {
  // The reference from the batch pieces: the samples followed by copies of the last one,
  // derivatives by angular_derivatives (weights from the time stamps), targets by
  // orientation_forcing_targets, weights by solve_weights.
  const Eigen::Index held = 301, count = 451;
  const double dt = 1.5 / static_cast<double>(held - 1);
  cdmp::Trajectory target;
  target.ts = Eigen::VectorXd::LinSpaced(count, 0.0, dt * static_cast<double>(count - 1));
  const cdmp::Trajectory movement = cdmp::test::analytic_movement(target.ts.head(held));
  target.qs = movement.qs;
  target.qs.resize(static_cast<std::size_t>(count), movement.qs.back());
  const cdmp::AngularDerivatives der = cdmp::angular_derivatives(target.ts, target.qs);
  target.omegas_world = der.omegas_world;
  target.domegas_world = der.domegas_world;
  cdmp::CartesianDmp dmp;
  dmp.basis = cdmp::Basis(20, dmp.constants.alpha_x);
  dmp.tau = 1.5;
  dmp.goal_o = movement.qs.back();
  for (const double ridge : {0.0, 1e-6}) {
    const MatrixX3 reference = cdmp::solve_weights(
        cdmp::sample_phases(target.ts, dmp.tau, dmp.constants.alpha_x),
        cdmp::orientation_forcing_targets(target, dmp.tau, dmp.goal_o, dmp.constants),
        Eigen::VectorXd::Ones(count), dmp.basis, ridge);
    const MatrixX3 w = cdmp::fit_orientation(dmp, target.ts, movement.qs, dt, ridge);
    INFO("ridge " << ridge);
    CHECK((w - reference).norm() <= 1e-9 * reference.norm());
    CHECK(reference.norm() > 1.0);  // a movement that needs a forcing term
  }
  CHECK_THROWS_AS(cdmp::fit_orientation(dmp, target.ts.head(held - 1), movement.qs, dt, 0.0),
                  cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::fit_orientation(dmp, target.ts, {}, dt, 0.0), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::fit_orientation(dmp, target.ts, movement.qs, dt, -1.0), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::fit_orientation(dmp, target.ts, movement.qs, 0.0, 0.0), cdmp::UsageError);
}
