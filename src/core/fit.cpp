#include "cdmp/fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "cdmp/rollout.hpp"
#include "cdmp/transformation.hpp"
#include "least_squares.hpp"

namespace cdmp {

namespace {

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
  if (const auto& search = options.basis_search) {
    positive(search->tolerance_rad, "the orientation fit tolerance");
    positive(search->tolerance_m, "the position fit tolerance");
    if (search->smallest < 2 || search->largest < search->smallest) {
      throw UsageError("the basis search needs 2 <= smallest <= largest, got " +
                       std::to_string(search->smallest) + " and " +
                       std::to_string(search->largest));
    }
  }
}

// The demonstration as fit() reads it: the recorded members are referenced where they are used
// (no copy of a long demo), the estimated ones owned. Orientations are referenced only when no
// orientation derivative is estimated: the forcing targets use the shorter-way log, which does
// not see the sign of q_j, so only the goal needs the sign of the sign-continuous trajectory.
struct Prepared {
  const MatrixX3* ps = nullptr;
  const std::vector<Quat>* qs = nullptr;
  const MatrixX3* vs = nullptr;
  const MatrixX3* as = nullptr;
  const MatrixX3* omegas = nullptr;
  const MatrixX3* domegas = nullptr;
  bool estimated_p = false;   // vs and as estimated from (smoothed) positions
  bool estimated_o = false;   // omegas and domegas estimated from (smoothed) orientations
  SmoothingChoice smoothing;  // what was applied (0 where nothing was smoothed)
  MatrixX3 own_ps, own_vs, own_as, own_omegas, own_domegas;
  std::vector<Quat> own_qs;  // sign-continuous (and smoothed)
  Quat goal_o;               // the last orientation, sign-continuous with the first
};

// The last of qs after make_sign_continuous, without copying qs.
Quat sign_continuous_last(const std::vector<Quat>& qs) {
  bool flipped = false;  // the sign make_sign_continuous gives q_{j-1}
  for (std::size_t j = 1; j < qs.size(); ++j) {
    const double d = qdot(qs[j], qs[j - 1]);
    flipped = (flipped ? -d : d) < 0.0;
  }
  Quat last = qs.back();
  if (flipped) last.coeffs() = -last.coeffs();
  return last;
}

// Throws DataError (no place: prepare() adds the demo) at the first sample whose estimated
// derivatives (a, b) are not finite: the differences of poses near the largest double overflow,
// and the least squares would only call the problem singular.
void check_estimated(const Trajectory& demo, const MatrixX3& a, const MatrixX3& b, const char* what,
                     const char* why) {
  for (Eigen::Index j = 0; j < a.rows(); ++j) {
    if (!a.row(j).allFinite() || !b.row(j).allFinite()) {
      throw DataError("", std::string(what) + " overflow (not finite) at sample " +
                              std::to_string(j) + " (t = " + num(demo.ts(j)) + " s): " + why);
    }
  }
}

// The velocity at an end the smoothing found at rest is zero: the smoothed curve has zero
// slope there (smoothing.hpp), which the one-sided difference stencil of the first sample
// reproduces only up to its O(dt^2) error.
void at_rest(MatrixX3& velocities, const std::array<bool, 2>& rest) {
  if (rest[0]) velocities.row(0).setZero();
  if (rest[1]) velocities.row(velocities.rows() - 1).setZero();
}

void prepare(const Trajectory& demo, const FitOptions& options, Prepared& out) {
  check_demo(demo);
  out.estimated_p = !(options.use_recorded_derivatives && demo.vs && demo.as);
  out.estimated_o = !(options.use_recorded_derivatives && demo.omegas_world && demo.domegas_world);
  try {
    const SmoothingOptions& smoothing = options.smoothing;
    if (smoothing.enabled && (out.estimated_p || out.estimated_o)) {
      out.smoothing = choose_smoothing(demo.ts, demo.ps, demo.qs, smoothing);
    }
    if (!out.estimated_p) out.smoothing.position_s = 0.0;
    if (!out.estimated_o) out.smoothing.orientation_s = 0.0;
    if (out.estimated_p) {
      out.own_ps = smooth_positions(demo.ts, demo.ps, out.smoothing, smoothing.degree);
      out.own_vs = first_derivative(demo.ts, out.own_ps);
      out.own_as = second_derivative(demo.ts, out.own_ps);
      at_rest(out.own_vs, out.smoothing.position_rest);
      check_estimated(demo, out.own_vs, out.own_as, "position velocities/accelerations",
                      "positions too large to differentiate");
      out.ps = &out.own_ps;
      out.vs = &out.own_vs;
      out.as = &out.own_as;
    } else {
      out.ps = &demo.ps;
      out.vs = &*demo.vs;
      out.as = &*demo.as;
    }
    if (out.estimated_o) {
      out.own_qs = demo.qs;
      make_sign_continuous(out.own_qs);
      out.own_qs = smooth_orientations(demo.ts, out.own_qs, out.smoothing, smoothing.degree);
      AngularDerivatives angular = angular_derivatives(demo.ts, out.own_qs);
      out.own_omegas = std::move(angular.omegas_world);
      out.own_domegas = std::move(angular.domegas_world);
      at_rest(out.own_omegas, out.smoothing.orientation_rest);
      check_estimated(demo, out.own_omegas, out.own_domegas, "angular velocities/accelerations",
                      "time steps too small to differentiate the orientations");
      out.qs = &out.own_qs;
      out.omegas = &out.own_omegas;
      out.domegas = &out.own_domegas;
      out.goal_o = out.own_qs.back();
    } else {
      out.qs = &demo.qs;
      out.omegas = &*demo.omegas_world;
      out.domegas = &*demo.domegas_world;
      out.goal_o = sign_continuous_last(demo.qs);
    }
  } catch (const DataError& e) {
    throw DataError(demo.name, e.what());
  }
}

}  // namespace

Trajectory prepare_demo(const Trajectory& demo, const FitOptions& options) {
  Prepared prepared;
  prepare(demo, options, prepared);
  Trajectory out;
  out.name = demo.name;
  out.query = demo.query;
  out.ts = demo.ts;
  out.ps = *prepared.ps;
  if (prepared.estimated_o) {
    out.qs = std::move(prepared.own_qs);
  } else {
    out.qs = demo.qs;
    make_sign_continuous(out.qs);
  }
  out.vs = *prepared.vs;
  out.as = *prepared.as;
  out.omegas_world = *prepared.omegas;
  out.domegas_world = *prepared.domegas;
  return out;
}

Eigen::VectorXd sample_phases(const Eigen::VectorXd& ts, double tau, double alpha_x) {
  Eigen::VectorXd xs(ts.size());
  for (Eigen::Index j = 0; j < ts.size(); ++j)
    xs(j) = phase(ts(j) - ts(0), tau, alpha_x);  // Eq. 20
  return xs;
}

MatrixX3 position_forcing_targets(const Trajectory& demo, double tau, const Eigen::Vector3d& goal_p,
                                  const DmpConstants& constants, Formulation formulation) {
  if (!demo.vs || !demo.as) {
    throw UsageError("position forcing targets need velocities and accelerations (prepare_demo)");
  }
  MatrixX3 targets(demo.size(), 3);
  for (Eigen::Index j = 0; j < demo.size(); ++j) {
    targets.row(j) = position_forcing_target(formulation, demo.ps.row(j), demo.vs->row(j),
                                             demo.as->row(j), tau, goal_p, constants);
  }
  return targets;
}

MatrixX3 orientation_forcing_targets(const Trajectory& demo, double tau, const Quat& goal_o,
                                     const DmpConstants& constants, Formulation formulation) {
  if (!demo.omegas_world || !demo.domegas_world) {
    throw UsageError(
        "orientation forcing targets need angular velocities and accelerations (prepare_demo)");
  }
  MatrixX3 targets(demo.size(), 3);
  for (Eigen::Index j = 0; j < demo.size(); ++j) {
    targets.row(j) = orientation_forcing_target(formulation, demo.qs[static_cast<std::size_t>(j)],
                                                demo.omegas_world->row(j),
                                                demo.domegas_world->row(j), tau, goal_o, constants);
  }
  return targets;
}

namespace {

// The normal equations of the weighted least squares of solve_weights (Eq. 25), accumulated one
// sample at a time, for `columns` right-hand columns that share the normal matrix X^T S X (built
// and factored once). Only the lower triangle of its band is accumulated (the Cholesky
// factorization reads no more).
class NormalEquations {
 public:
  NormalEquations(const Basis& basis, Eigen::Index columns)
      : basis_(basis),
        normal_(Eigen::MatrixXd::Zero(basis.size(), basis.size())),
        rhs_(Eigen::MatrixXd::Zero(columns, basis.size())),
        psi_(basis.size()) {}

  // Adds the sample at phase x with weight s > 0 and targets f (`columns` values).
  void add(double x, double s, const double* f) {
    // Eq. 25's row psi_i(x) x / sum_k psi_k(x) over the kernels within 1e-12 of the largest
    // (Basis::active_kernels): a kernel left out changes the sums by less than N * 1e-12
    // relative, far below the accuracy of any forcing target, and the cost per sample is
    // O(N_active^2) instead of O(N^2).
    double sum = 0.0;
    const Basis::KernelRange active = basis_.active_kernels(x, psi_.data(), sum, hint_);
    const double scale = x / sum;
    const Eigen::Index lo = active.first;
    const Eigen::Index hi = active.first + active.count - 1;
    for (Eigen::Index i = lo; i <= hi; ++i) psi_(i) *= scale;
    const Eigen::Index columns = rhs_.rows();
    band_ = std::max(band_, hi - lo);
    for (Eigen::Index a = lo; a <= hi; ++a) {
      const double sa = s * psi_(a);
      if (sa == 0.0) continue;
      double* column = normal_.col(a).data();
      for (Eigen::Index b = a; b <= hi; ++b) column[b] += sa * psi_(b);
      double* r = rhs_.col(a).data();
      for (Eigen::Index c = 0; c < columns; ++c) r[c] += sa * f[c];
    }
  }

  // The weights (N x columns), lambda = ridge * trace / N (FitOptions::ridge).
  Eigen::MatrixXd solve(double ridge) {
    const Eigen::Index n = basis_.size();
    const auto refused = [n](double rcond) {
      return "the least-squares problem for " + std::to_string(n) +
             " basis functions is singular or ill-conditioned (reciprocal condition " + num(rcond) +
             "): use fewer basis functions, more samples or a ridge > 0";
    };
    if (n <= kDenseBasis) {
      return detail::solve_normal_equations(normal_, rhs_.transpose(), ridge, refused);
    }
    return solve_banded(ridge, refused);
  }

 private:
  // Up to this N the normal matrix is factored dense (as it always was); beyond, as the sparse
  // band it is: a sample touches only its active kernels, so X^T S X is zero more than band_
  // off the diagonal, and Eigen's sparse Cholesky (natural order: no fill outside the band)
  // costs O(N band^2) instead of O(N^3).
  static constexpr Eigen::Index kDenseBasis = 200;

  template <class Refused>
  Eigen::MatrixXd solve_banded(double ridge, const Refused& refused) {
    const Eigen::Index n = basis_.size();
    const double lambda = ridge > 0.0 ? ridge * normal_.trace() / static_cast<double>(n) : 0.0;
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(n * (band_ + 1)));
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index b = a; b <= std::min(n - 1, a + band_); ++b) {
        const double value = normal_(b, a) + (a == b ? lambda : 0.0);
        if (value != 0.0 || a == b) entries.emplace_back(b, a, value);
      }
    }
    Eigen::SparseMatrix<double> sparse(n, n);
    sparse.setFromTriplets(entries.begin(), entries.end());
    const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                               Eigen::NaturalOrdering<int>>
        llt(sparse);
    // The reciprocal condition estimated from the factor's diagonal, (min L_ii / max L_ii)^2,
    // which is at least as large as the true one: a cheap guard, not a bound.
    double rcond = 0.0;
    if (llt.info() == Eigen::Success) {
      const Eigen::VectorXd diagonal = Eigen::SparseMatrix<double>(llt.matrixL()).diagonal();
      rcond = std::pow(diagonal.minCoeff() / diagonal.maxCoeff(), 2);
    }
    if (llt.info() != Eigen::Success || !(rcond >= detail::kMinReciprocalCondition)) {
      throw NumericalError(refused(rcond));
    }
    return llt.solve(Eigen::MatrixXd(rhs_.transpose()));
  }

  const Basis& basis_;
  Eigen::MatrixXd normal_;  // (N x N) X^T S X, lower triangle of the band
  Eigen::MatrixXd rhs_;     // (columns x N) (X^T S F)^T: a sample's columns are adjacent
  Eigen::VectorXd psi_;     // (N) regressor scratch
  Eigen::Index hint_ = 0;   // Basis::active_kernels: consecutive samples have nearby phases
  Eigen::Index band_ = 0;   // the largest hi - lo of a sample's active kernels
};

void check_ridge(double ridge) {
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) {
    throw UsageError("ridge must be a finite number >= 0, got " + num(ridge));
  }
}

}  // namespace

Eigen::MatrixXd detail::solve_normal_equations(
    Eigen::MatrixXd& normal, const Eigen::Ref<const Eigen::MatrixXd>& rhs, double ridge,
    const std::function<std::string(double rcond)>& refused) {
  if (ridge > 0.0) {
    normal.diagonal().array() += ridge * normal.trace() / static_cast<double>(normal.rows());
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(normal);
  if (llt.info() != Eigen::Success || !(llt.rcond() >= kMinReciprocalCondition)) {
    throw NumericalError(refused(llt.info() == Eigen::Success ? llt.rcond() : 0.0));
  }
  return llt.solve(rhs);
}

MatrixX3 solve_weights(const Eigen::VectorXd& phases, const MatrixX3& targets,
                       const Eigen::VectorXd& sample_weights, const Basis& basis, double ridge) {
  const Eigen::Index count = phases.size();
  if (targets.rows() != count || sample_weights.size() != count) {
    throw UsageError("solve_weights: " + std::to_string(count) + " phases, " +
                     std::to_string(targets.rows()) + " targets and " +
                     std::to_string(sample_weights.size()) + " sample weights");
  }
  check_ridge(ridge);
  NormalEquations equations(basis, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const double s = sample_weights(j);
    if (!(s >= 0.0) || !std::isfinite(s)) {
      throw UsageError("solve_weights: sample weight " + std::to_string(j) +
                       " must be finite and >= 0, got " + num(s));
    }
    if (s == 0.0) continue;
    const double f[3] = {targets(j, 0), targets(j, 1), targets(j, 2)};
    equations.add(phases(j), s, f);
  }
  return equations.solve(ridge);
}

MatrixX3 fit_orientation(const CartesianDmp& dmp, const Eigen::VectorXd& ts,
                         const std::vector<Quat>& qs, double dt, double ridge) {
  const Eigen::Index count = ts.size();
  const auto held = static_cast<Eigen::Index>(qs.size());
  if (held < 1 || held > count) {
    throw UsageError("fit_orientation: " + std::to_string(held) + " orientations for " +
                     std::to_string(count) + " time stamps");
  }
  check_ridge(ridge);
  const UniformAngularStencils stencils(count, dt);
  NormalEquations equations(dmp.basis, 3);
  Eigen::Vector3d f_rest = Eigen::Vector3d::Zero();
  bool have_rest = false;
  for (Eigen::Index j = 0; j < count; ++j) {
    const bool at_rest = stencils.at_rest(j, held);
    Eigen::Vector3d f;
    if (at_rest && have_rest) {
      f = f_rest;  // the same stencil over the same samples: the same target
    } else {
      Eigen::Vector3d omega, domega;
      stencils.at(qs, j, omega, domega);
      f = orientation_forcing_target(dmp.formulation,
                                     qs[static_cast<std::size_t>(std::min(j, held - 1))], omega,
                                     domega, dmp.tau, dmp.goal_o, dmp.constants);
      if (at_rest) {
        f_rest = f;
        have_rest = true;
      }
    }
    const double targets[3] = {f(0), f(1), f(2)};
    equations.add(phase(ts(j) - ts(0), dmp.tau, dmp.constants.alpha_x), 1.0, targets);  // Eq. 20
  }
  return equations.solve(ridge);
}

namespace {

// |X_j w - F_j| accumulated over samples: X_j by Basis::active_kernels (within 1e-12 relative
// of Basis::regressors), so a residual costs O(N_active).
class Residuals {
 public:
  explicit Residuals(const Basis& basis) : basis_(basis), psi_(basis.size()) {}

  // Adds the samples at phase x: one residual per weight set, |w^T X(x) - f|, f 3 values each.
  void add(double x, std::initializer_list<std::pair<const MatrixX3*, const double*>> sets,
           double* squares, double* max) {
    double sum = 0.0;
    const Basis::KernelRange active = basis_.active_kernels(x, psi_.data(), sum, hint_);
    const auto phi = psi_.segment(active.first, active.count) * (x / sum);
    int s = 0;
    for (const auto& [weights, f] : sets) {
      const Eigen::Vector3d fitted =
          weights->middleRows(active.first, active.count).transpose() * phi;
      const double r = (fitted - Eigen::Vector3d(f[0], f[1], f[2])).norm();
      squares[s] += r * r;
      max[s] = std::max(max[s], r);
      ++s;
    }
  }

 private:
  const Basis& basis_;
  Eigen::VectorXd psi_;
  Eigen::Index hint_ = 0;
};

double rms_of(double squares, Eigen::Index count) {
  return count > 0 ? std::sqrt(squares / static_cast<double>(count)) : 0.0;
}

}  // namespace

void forcing_residuals(const Eigen::VectorXd& phases, const MatrixX3& targets,
                       const MatrixX3& weights, const Basis& basis, double& rms, double& max) {
  Residuals residuals(basis);
  double squares = 0.0;
  max = 0.0;
  for (Eigen::Index j = 0; j < phases.size(); ++j) {
    const double f[3] = {targets(j, 0), targets(j, 1), targets(j, 2)};
    residuals.add(phases(j), {{&weights, f}}, &squares, &max);
  }
  rms = rms_of(squares, phases.size());
}

namespace {

// The forcing targets of sample j of the prepared demo: f[0..2] position, f[3..5] orientation.
// Throws DataError (place: the demo) where a target is not finite: recorded derivatives that are
// not, or positions and derivatives so large that the target overflows.
void sample_targets(const Trajectory& demo, const Prepared& p, Eigen::Index j, double tau,
                    const CartesianDmp& dmp, double* f) {
  const Eigen::Vector3d fp = position_forcing_target(dmp.formulation, p.ps->row(j), p.vs->row(j),
                                                     p.as->row(j), tau, dmp.goal_p, dmp.constants);
  const Eigen::Vector3d fo = orientation_forcing_target(
      dmp.formulation, (*p.qs)[static_cast<std::size_t>(j)], p.omegas->row(j), p.domegas->row(j),
      tau, dmp.goal_o, dmp.constants);
  for (int c = 0; c < 3; ++c) {
    f[c] = fp(c);
    f[3 + c] = fo(c);
  }
  if (fp.allFinite() && fo.allFinite()) return;
  const std::string at = " at sample " + std::to_string(j) + " (t = " + num(demo.ts(j)) + " s)";
  const bool p_derivatives = p.vs->row(j).allFinite() && p.as->row(j).allFinite();
  const bool o_derivatives = p.omegas->row(j).allFinite() && p.domegas->row(j).allFinite();
  std::string what;
  if (!p_derivatives) {  // estimated ones are checked by prepare()
    what = "recorded velocities/accelerations are not finite" + at;
  } else if (!o_derivatives) {
    what = "recorded angular velocities/accelerations are not finite" + at;
  } else if (!fp.allFinite()) {
    what = "the position forcing target overflows (not finite)" + at +
           ": positions or their derivatives too large";
  } else {
    what = "the orientation forcing target overflows (not finite)" + at +
           ": angular velocities or accelerations too large";
  }
  throw DataError(demo.name, what);
}

}  // namespace

namespace {

// The DMP of the prepared demo with N kernels (all but the weights from the demo, Eq. 27; the
// weights by solve_weights with every s_j = 1).
CartesianDmp fit_prepared(const Trajectory& demo, const Prepared& prepared,
                          const FitOptions& options, int n_basis) {
  const Eigen::Index count = demo.size();
  const Eigen::Index last = count - 1;
  CartesianDmp dmp;
  dmp.name = demo.name;
  dmp.query = demo.query;
  dmp.formulation = options.formulation;
  dmp.constants = options.constants;
  dmp.basis = Basis(n_basis, options.constants.alpha_x);
  dmp.tau = demo.ts(last) - demo.ts(0);  // Eq. 27
  dmp.p0 = prepared.ps->row(0).transpose();
  dmp.v0 = prepared.vs->row(0).transpose();
  dmp.goal_p = prepared.ps->row(last).transpose();  // Eq. 27
  dmp.q0 = prepared.qs->front();
  dmp.omega0_world = prepared.omegas->row(0).transpose();
  dmp.goal_o = prepared.goal_o;  // Eq. 27, sign-continuous with the trajectory

  // One normal matrix for both (every s_j = 1): position in columns 0-2, orientation in 3-5.
  // Sample by sample, so that no T-sized temporary is made.
  NormalEquations equations(dmp.basis, 6);
  double f[6];
  for (Eigen::Index j = 0; j < count; ++j) {
    sample_targets(demo, prepared, j, dmp.tau, dmp, f);
    equations.add(phase(demo.ts(j) - demo.ts(0), dmp.tau, dmp.constants.alpha_x), 1.0,
                  f);  // Eq. 20
  }
  const Eigen::MatrixXd weights = equations.solve(options.ridge);
  dmp.weights_p = weights.leftCols(3);
  dmp.weights_o = weights.rightCols(3);
  return dmp;
}

// RK4 at about a tenth of the kernels' spacing in time (tau / N) and at most about tau / 500
// (between two compared samples, the whole number of equal steps nearest to it; the
// transformation system's time constant is tau / alpha_z, tau / 48): its global error goes as
// (h / time constant)^4; on the 36 robotasks demos and a 1000-sample synthetic demo RK4 at these
// steps (one per sample there) differs from steps of tau / 20000 by at most 6e-10 rad and 1e-11 m
// RMS, seven orders below the basis search's tolerances. Steps of a fixed 1 ms made a 16 s demo's
// basis search take 16000 RK4 steps per candidate N, most of the default fit of a real recording;
// steps of tau / 2000 still took three per sample of a 1000-sample demo.
int reproduction_steps(const CartesianDmp& dmp) {
  return std::max(500, 10 * static_cast<int>(dmp.weights_p.rows()));
}

// reproduction_error compared at every `stride`-th sample and the last (the RMS over those),
// stepping straight over the samples in between.
Reproduction reproduce_every(const CartesianDmp& dmp, const Eigen::VectorXd& ts, const MatrixX3& ps,
                             const std::vector<Quat>& qs, Eigen::Index stride) {
  const double step = dmp.tau / reproduction_steps(dmp);
  DmpRunner runner(dmp, Integrator::rk4);
  Reproduction r;
  double sum_p = 0.0;
  double sum_o = 0.0;
  Eigen::Index compared = 0;
  const Eigen::Index last = ts.size() - 1;
  const auto next = [&](Eigen::Index j) {
    return j == last ? last + 1 : std::min(j + stride, last);
  };
  for (Eigen::Index j = 0, previous = 0; j <= last; previous = j, j = next(j)) {
    if (j > 0) {
      const double span = ts(j) - ts(previous);
      const auto steps = std::max(1L, std::lround(span / step));
      for (long k = 0; k < steps; ++k) runner.step(span / static_cast<double>(steps));
    }
    const double ep = (runner.state().p - ps.row(j).transpose()).norm();
    const double eo = distance(runner.state().q, qs[static_cast<std::size_t>(j)]);
    sum_p += ep * ep;
    sum_o += eo * eo;
    ++compared;
    r.max_position = std::max(r.max_position, ep);
    r.max_orientation = std::max(r.max_orientation, eo);
  }
  const auto n = static_cast<double>(compared);
  r.rms_position = std::sqrt(sum_p / n);
  r.rms_orientation = std::sqrt(sum_o / n);
  return r;
}

void report_residuals(const Trajectory& demo, const Prepared& prepared, const CartesianDmp& dmp,
                      FitReport& report) {
  const Eigen::Index count = demo.size();
  Residuals residuals(dmp.basis);
  double squares[2] = {0.0, 0.0};
  double max[2] = {0.0, 0.0};
  double f[6];
  for (Eigen::Index j = 0; j < count; ++j) {
    sample_targets(demo, prepared, j, dmp.tau, dmp, f);
    residuals.add(phase(demo.ts(j) - demo.ts(0), dmp.tau, dmp.constants.alpha_x),
                  {{&dmp.weights_p, f}, {&dmp.weights_o, f + 3}}, squares, max);
  }
  report.rms_position = rms_of(squares[0], count);
  report.max_position = max[0];
  report.rms_orientation = rms_of(squares[1], count);
  report.max_orientation = max[1];
}

// The basis search's check: the prepared (smoothed) poses, compared where the RK4 steps fall when
// the samples are denser than the steps (stride: the samples per step, rounded; a 1 kHz recording
// of 10 s at N = 50: every 20th sample), which estimates the RMS of an error that varies no faster
// than the kernels do (it is smoothed when the demo was) from at least 2/3 of the steps, 333
// samples or more; at every sample when the samples are sparser.
Reproduction reproduce_prepared(const CartesianDmp& dmp, const Trajectory& demo,
                                const Prepared& prepared) {
  const double intervals = static_cast<double>(demo.size() - 1);
  const auto stride = std::max<Eigen::Index>(1, std::lround(intervals / reproduction_steps(dmp)));
  return reproduce_every(dmp, demo.ts, *prepared.ps, *prepared.qs, stride);
}

bool within(const Reproduction& r, const BasisSearch& search) {
  return r.rms_orientation <= search.tolerance_rad && r.rms_position <= search.tolerance_m;
}

// BasisSearch: the smallest N on the doubling series from `smallest` (50, 100, 200, ...) that is
// within tolerance, then bisected down towards the last N that was not, to 10 %; the largest N
// allowed (min(largest, T / 2)) when none is.
int search_basis(const Trajectory& demo, const Prepared& prepared, const FitOptions& options,
                 CartesianDmp& best) {
  const BasisSearch& search = *options.basis_search;
  const int cap = std::max(2, std::min(search.largest, static_cast<int>(demo.size() / 2)));
  const auto passes = [&](int n, CartesianDmp& dmp) {
    try {
      dmp = fit_prepared(demo, prepared, options, n);
    } catch (const NumericalError&) {
      return false;  // too many kernels for the samples: not a candidate
    }
    return within(reproduce_prepared(dmp, demo, prepared), search);
  };
  int failed = 0;
  int n = std::min(std::max(2, search.smallest), cap);
  CartesianDmp dmp;
  for (;; n = std::min(2 * n, cap)) {
    if (passes(n, dmp)) break;
    failed = n;
    if (n == cap) {
      best = fit_prepared(demo, prepared, options, cap);  // none is within tolerance
      return cap;
    }
  }
  best = std::move(dmp);
  while (failed > 0 && n - failed > std::max(1, n / 10)) {
    const int middle = failed + (n - failed) / 2;
    if (passes(middle, dmp)) {
      n = middle;
      best = std::move(dmp);
    } else {
      failed = middle;
    }
  }
  return n;
}

}  // namespace

Reproduction reproduction_error(const CartesianDmp& dmp, const Eigen::VectorXd& ts,
                                const MatrixX3& ps, const std::vector<Quat>& qs) {
  return reproduce_every(dmp, ts, ps, qs, 1);
}

CartesianDmp fit(const Trajectory& demo, const FitOptions& options, FitReport* report,
                 FitRecord* record) {
  check_options(options);
  Prepared prepared;
  prepare(demo, options, prepared);
  CartesianDmp dmp;
  int n_basis = options.n_basis;
  if (options.basis_search) {
    n_basis = search_basis(demo, prepared, options, dmp);
  } else {
    dmp = fit_prepared(demo, prepared, options, n_basis);
  }
  if (record) {
    record->recorded_position = !prepared.estimated_p;
    record->recorded_orientation = !prepared.estimated_o;
    record->smoothing = prepared.smoothing;
    record->n_basis = n_basis;
  }
  if (report) report_residuals(demo, prepared, dmp, *report);
  return dmp;
}

int choose_basis(const Trajectory& demo, const FitOptions& options) {
  if (!options.basis_search) return options.n_basis;
  check_options(options);
  Prepared prepared;
  prepare(demo, options, prepared);
  CartesianDmp dmp;
  return search_basis(demo, prepared, options, dmp);
}

}  // namespace cdmp
