#include "cdmp/fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>

#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"

namespace cdmp {

namespace {

// Below this reciprocal condition number of the normal matrix, the weights are dominated by
// rounding (double precision has 1e-16): the problem needs a ridge or fewer kernels.
constexpr double kMinReciprocalCondition = 1e-14;

constexpr Eigen::Index kMinFitSamples = 4;

std::string num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

void check_demo(const Trajectory& demo) {
  const Eigen::Index count = demo.ts.size();
  if (count < kMinFitSamples) {
    throw DataError(demo.name, "fitting a DMP needs at least " + std::to_string(kMinFitSamples) +
                                   " samples, got " + std::to_string(count));
  }
  const auto check_rows = [&](Eigen::Index rows, const char* member) {
    if (rows != count) {
      throw DataError(demo.name, std::string(member) + " has " + std::to_string(rows) +
                                     " samples, expected " + std::to_string(count));
    }
  };
  check_rows(demo.ps.rows(), "positions");
  check_rows(static_cast<Eigen::Index>(demo.qs.size()), "orientations");
  if (demo.vs) check_rows(demo.vs->rows(), "velocities");
  if (demo.as) check_rows(demo.as->rows(), "accelerations");
  if (demo.omegas_world) check_rows(demo.omegas_world->rows(), "angular velocities");
  if (demo.domegas_world) check_rows(demo.domegas_world->rows(), "angular accelerations");
}

void check_options(const FitOptions& options) {
  const auto positive = [](double value, const char* what) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw UsageError(std::string(what) + " must be a finite number > 0, got " + num(value));
    }
  };
  positive(options.constants.alpha_z, "alpha_z");
  positive(options.constants.beta_z, "beta_z");
  positive(options.constants.alpha_x, "alpha_x");
  if (!(options.ridge >= 0.0) || !std::isfinite(options.ridge)) {
    throw UsageError("ridge must be a finite number >= 0, got " + num(options.ridge));
  }
  if (options.n_basis < 2) {
    throw UsageError("the number of basis functions must be >= 2, got " +
                     std::to_string(options.n_basis));
  }
}

}  // namespace

Trajectory prepare_demo(const Trajectory& demo, const FitOptions& options) {
  check_demo(demo);
  Trajectory out = demo;
  make_sign_continuous(out.qs);
  try {
    if (!(options.use_recorded_derivatives && demo.vs && demo.as)) {
      out.ps = smooth_positions(out.ts, out.ps, options.smoothing);
      out.vs = first_derivative(out.ts, out.ps);
      out.as = second_derivative(out.ts, out.ps);
    }
    if (!(options.use_recorded_derivatives && demo.omegas_world && demo.domegas_world)) {
      out.qs = smooth_orientations(out.ts, out.qs, options.smoothing);
      AngularDerivatives angular = angular_derivatives(out.ts, out.qs);
      out.omegas_world = std::move(angular.omegas_world);
      out.domegas_world = std::move(angular.domegas_world);
    }
  } catch (const DataError& e) {
    throw DataError(demo.name, e.what());
  }
  return out;
}

Eigen::VectorXd sample_phases(const Eigen::VectorXd& ts, double tau, double alpha_x) {
  Eigen::VectorXd xs(ts.size());
  for (Eigen::Index j = 0; j < ts.size(); ++j)
    xs(j) = phase(ts(j) - ts(0), tau, alpha_x);  // Eq. 20
  return xs;
}

MatrixX3 position_forcing_targets(const Trajectory& demo, double tau, const Eigen::Vector3d& goal_p,
                                  const DmpConstants& constants) {
  if (!demo.vs || !demo.as) {
    throw UsageError("position forcing targets need velocities and accelerations (prepare_demo)");
  }
  const MatrixX3& vs = *demo.vs;
  const MatrixX3& as = *demo.as;
  MatrixX3 targets(demo.size(), 3);
  for (Eigen::Index j = 0; j < demo.size(); ++j) {
    // The position transformation system solved for f, with z = tau v and dz/dt = tau a.
    const Eigen::Vector3d y = demo.ps.row(j).transpose();
    targets.row(j) =
        (tau * tau * as.row(j).transpose() -
         constants.alpha_z * (constants.beta_z * (goal_p - y) - tau * vs.row(j).transpose()))
            .transpose();
  }
  return targets;
}

MatrixX3 orientation_forcing_targets(const Trajectory& demo, double tau, const Quat& goal_o,
                                     const DmpConstants& constants) {
  if (!demo.omegas_world || !demo.domegas_world) {
    throw UsageError(
        "orientation forcing targets need angular velocities and accelerations (prepare_demo)");
  }
  const MatrixX3& omegas = *demo.omegas_world;
  const MatrixX3& domegas = *demo.domegas_world;
  MatrixX3 targets(demo.size(), 3);
  for (Eigen::Index j = 0; j < demo.size(); ++j) {
    // Eq. 1 solved for f_o, eta = tau omega_world; 2 qlog_short(g_o * conj(q_j)), half-angle log.
    const Eigen::Vector3d to_goal = 2.0 * log_difference(goal_o, demo.qs[j]);
    targets.row(j) =
        (tau * tau * domegas.row(j).transpose() -
         constants.alpha_z * (constants.beta_z * to_goal - tau * omegas.row(j).transpose()))
            .transpose();
  }
  return targets;
}

namespace {

// The weighted least squares of solve_weights (Eq. 25) for several target sets at once: they
// share the normal matrix X^T S X, which is built and factored once, with 3 right-hand columns
// per set. sample_weights == nullptr: every s_j = 1. Returns (N x 3 * targets.size()).
Eigen::MatrixXd solve_normal_equations(const Eigen::VectorXd& phases,
                                       std::initializer_list<const MatrixX3*> targets,
                                       const Eigen::VectorXd* sample_weights, const Basis& basis,
                                       double ridge) {
  const Eigen::Index count = phases.size();
  for (const MatrixX3* t : targets) {
    if (t->rows() != count || (sample_weights && sample_weights->size() != count)) {
      throw UsageError("solve_weights: " + std::to_string(count) + " phases, " +
                       std::to_string(t->rows()) + " targets and " +
                       std::to_string(sample_weights ? sample_weights->size() : count) +
                       " sample weights");
    }
  }
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) {
    throw UsageError("ridge must be a finite number >= 0, got " + num(ridge));
  }
  const Eigen::Index n = basis.size();
  const auto columns = static_cast<Eigen::Index>(3 * targets.size());
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);     // X^T S X (Eq. 25's X)
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, columns);  // X^T S F, 3 columns per set
  Eigen::VectorXd row(n);
  for (Eigen::Index j = 0; j < count; ++j) {
    const double s = sample_weights ? (*sample_weights)(j) : 1.0;
    if (!(s >= 0.0) || !std::isfinite(s)) {
      throw UsageError("solve_weights: sample weight " + std::to_string(j) +
                       " must be finite and >= 0, got " + num(s));
    }
    if (s == 0.0) continue;
    // Eq. 25's row psi_i(x) x / sum_k psi_k(x) over the kernels within 1e-12 of the largest
    // (Basis::active_regressors): a kernel left out changes the sums by less than N * 1e-12
    // relative, far below the accuracy of any forcing target, and the cost per sample is
    // O(N_active^2) instead of O(N^2). Accumulate the lower triangle of the band only (the
    // Cholesky factorization reads no more).
    const Basis::KernelRange active = basis.active_regressors(phases(j), row);
    const Eigen::Index lo = active.first;
    const Eigen::Index hi = active.first + active.count - 1;
    for (Eigen::Index a = lo; a <= hi; ++a) {
      const double sa = s * row(a);
      if (sa == 0.0) continue;
      double* column = normal.col(a).data();
      for (Eigen::Index b = a; b <= hi; ++b) column[b] += sa * row(b);
      Eigen::Index c = 0;
      for (const MatrixX3* t : targets) {
        for (int k = 0; k < 3; ++k) rhs(a, c++) += sa * (*t)(j, k);
      }
    }
  }
  if (ridge > 0.0) {
    normal.diagonal().array() += ridge * normal.trace() / static_cast<double>(n);
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(normal);
  if (llt.info() != Eigen::Success || !(llt.rcond() >= kMinReciprocalCondition)) {
    throw NumericalError("the least-squares problem for " + std::to_string(n) +
                         " basis functions is singular or ill-conditioned (reciprocal condition " +
                         num(llt.info() == Eigen::Success ? llt.rcond() : 0.0) +
                         "): use fewer basis functions, more samples or a ridge > 0");
  }
  return llt.solve(rhs);
}

}  // namespace

MatrixX3 solve_weights(const Eigen::VectorXd& phases, const MatrixX3& targets,
                       const Eigen::VectorXd& sample_weights, const Basis& basis, double ridge) {
  return solve_normal_equations(phases, {&targets}, &sample_weights, basis, ridge);
}

void forcing_residuals(const Eigen::VectorXd& phases, const MatrixX3& targets,
                       const MatrixX3& weights, const Basis& basis, double& rms, double& max) {
  Eigen::VectorXd row(basis.size());
  double squares = 0.0;
  max = 0.0;
  for (Eigen::Index j = 0; j < phases.size(); ++j) {
    basis.regressors(phases(j), row);
    const double r = (weights.transpose() * row - targets.row(j).transpose()).norm();
    squares += r * r;
    max = std::max(max, r);
  }
  rms = phases.size() > 0 ? std::sqrt(squares / static_cast<double>(phases.size())) : 0.0;
}

CartesianDmp fit(const Trajectory& demo, const FitOptions& options, FitReport* report) {
  check_options(options);
  const Trajectory prepared = prepare_demo(demo, options);
  const Eigen::Index last = prepared.size() - 1;

  CartesianDmp dmp;
  dmp.name = demo.name;
  dmp.query = demo.query;
  dmp.constants = options.constants;
  dmp.basis = Basis(options.n_basis, options.constants.alpha_x);
  dmp.tau = prepared.ts(last) - prepared.ts(0);  // Eq. 27
  dmp.p0 = prepared.ps.row(0).transpose();
  dmp.v0 = prepared.vs->row(0).transpose();
  dmp.goal_p = prepared.ps.row(last).transpose();  // Eq. 27
  dmp.q0 = prepared.qs.front();
  dmp.omega0_world = prepared.omegas_world->row(0).transpose();
  dmp.goal_o = prepared.qs.back();  // Eq. 27, sign-continuous with the trajectory

  const Eigen::VectorXd phases = sample_phases(prepared.ts, dmp.tau, dmp.constants.alpha_x);
  const MatrixX3 targets_p = position_forcing_targets(prepared, dmp.tau, dmp.goal_p, dmp.constants);
  const MatrixX3 targets_o =
      orientation_forcing_targets(prepared, dmp.tau, dmp.goal_o, dmp.constants);
  // One normal matrix for both (every s_j = 1): position in columns 0-2, orientation in 3-5.
  const Eigen::MatrixXd weights =
      solve_normal_equations(phases, {&targets_p, &targets_o}, nullptr, dmp.basis, options.ridge);
  dmp.weights_p = weights.leftCols(3);
  dmp.weights_o = weights.rightCols(3);
  if (report) {
    forcing_residuals(phases, targets_p, dmp.weights_p, dmp.basis, report->rms_position,
                      report->max_position);
    forcing_residuals(phases, targets_o, dmp.weights_o, dmp.basis, report->rms_orientation,
                      report->max_orientation);
  }
  return dmp;
}

}  // namespace cdmp
