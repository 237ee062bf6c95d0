#include "cdmp/rollout.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cdmp/error.hpp"
#include "cdmp/transformation.hpp"

namespace cdmp {

namespace {

// A remaining time below this share of dt is rounding from accumulating t, not a step to take.
constexpr double kTimeRoundingShare = 1e-9;

std::string num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

void check_positive(double value, const char* what) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw UsageError(std::string(what) + " must be a finite number > 0, got " + num(value));
  }
}

// A rollout longer than this many samples is a mistake in dt or the end time, not a movement.
constexpr double kMaxSamples = 1e8;

// Throws UsageError when dt makes the integrator unstable on the linear part of the
// transformation system, tau dz/dt = -alpha_z beta_z e - alpha_z z, tau de/dt = z (e = y - g).
// Its eigenvalues lambda = (-alpha_z +- sqrt(alpha_z^2 - 4 alpha_z beta_z)) / (2 tau); a step is
// stable when the amplification |R(dt lambda)| < 1, with R(h) = 1 + h for Euler and the degree-4
// Taylor polynomial for RK4. Beyond it the rollout grows without bound instead of converging.
void check_stable_step(double dt, const CartesianDmp& dmp, Integrator integrator) {
  const double a = dmp.constants.alpha_z;
  const double b = dmp.constants.beta_z;
  const std::complex<double> root = std::sqrt(std::complex<double>(a * a - 4.0 * a * b, 0.0));
  for (const std::complex<double> lambda :
       {(-a + root) / (2.0 * dmp.tau), (-a - root) / (2.0 * dmp.tau)}) {
    const std::complex<double> h = dt * lambda;
    const std::complex<double> r =
        integrator == Integrator::euler
            ? 1.0 + h
            : 1.0 + h * (1.0 + h / 2.0 * (1.0 + h / 3.0 * (1.0 + h / 4.0)));
    if (!(std::abs(r) < 1.0) && std::abs(h) < 1e-12) {
      // |r| rounds to 1: each step changes the state by less than rounding, so nothing moves.
      throw UsageError("tau " + num(dmp.tau) + " s is too long for dt " + num(dt) +
                       " s: a step would change the state by less than the rounding of a double; "
                       "use a larger dt or a shorter tau");
    }
    if (!(std::abs(r) < 1.0)) {
      throw UsageError("dt " + num(dt) + " s is too large for a stable " +
                       (integrator == Integrator::euler ? "euler" : "rk4") +
                       " integration of this DMP (tau " + num(dmp.tau) + " s, alpha_z " + num(a) +
                       "); use a smaller dt");
    }
  }
}

Quat unit_or_throw(const Quat& q, const char* what) {
  const double norm = q.norm();
  if (!std::isfinite(norm) || !(norm > 0.0)) {
    throw UsageError(std::string(what) + " is not a valid quaternion (norm " + num(norm) + ")");
  }
  return q.normalized();
}

// d(sigma)/dt for q = from_rotation_vector(sigma) * q_n and angular velocity omega_world: the
// inverse of the right-trivialized dexp, omega - 1/2 sigma x omega + 1/12 sigma x (sigma x omega)
// + O(|sigma|^4 |omega|); the truncation keeps the Munthe-Kaas scheme of order 4.
Eigen::Vector3d dexp_inverse(const Eigen::Vector3d& sigma, const Eigen::Vector3d& omega) {
  const Eigen::Vector3d cross = sigma.cross(omega);
  return omega - 0.5 * cross + (1.0 / 12.0) * sigma.cross(cross);
}

}  // namespace

DmpRunner::DmpRunner(CartesianDmp dmp, Integrator integrator)
    : dmp_(std::move(dmp)), integrator_(integrator) {
  check_positive(dmp_.tau, "tau");
  const Eigen::Index n = dmp_.basis.size();
  if (n < 2) throw UsageError("the DMP has no basis (fewer than 2 kernels)");
  if (dmp_.weights_p.rows() != n || dmp_.weights_o.rows() != n) {
    throw UsageError("the DMP has " + std::to_string(n) + " kernels but " +
                     std::to_string(dmp_.weights_p.rows()) + " position and " +
                     std::to_string(dmp_.weights_o.rows()) + " orientation weight rows");
  }
  weights_.resize(n, 6);
  weights_.leftCols(3) = dmp_.weights_p;
  weights_.rightCols(3) = dmp_.weights_o;
  psi_.resize(n);
  reset();
}

void DmpRunner::reset() {
  state_.t = 0.0;
  state_.x = 1.0;  // Eq. 3: x(0) = 1
  state_.p = dmp_.p0;
  state_.z = dmp_.tau * dmp_.v0;
  state_.q = dmp_.q0.normalized();
  state_.eta = dmp_.tau * dmp_.omega0_world;
  kernel_hint_ = 0;
  accelerations(state_.x, state_.p, state_.z, state_.q, state_.eta, zdot_, etadot_);
}

void DmpRunner::set_goal(const Eigen::Vector3d& goal_p, const Quat& goal_o) {
  if (!goal_p.allFinite()) throw UsageError("new goal position is not finite");
  dmp_.goal_p = goal_p;
  dmp_.goal_o = unit_or_throw(goal_o, "new goal orientation");
  if (qdot(dmp_.goal_o, dmp_.q0) < 0.0) dmp_.goal_o.coeffs() = -dmp_.goal_o.coeffs();
  accelerations(state_.x, state_.p, state_.z, state_.q, state_.eta, zdot_, etadot_);
}

void DmpRunner::accelerations(double x, const Eigen::Vector3d& p, const Eigen::Vector3d& z,
                              const Quat& q, const Eigen::Vector3d& eta, Eigen::Vector3d& zdot,
                              Eigen::Vector3d& etadot) {
  const DmpConstants& k = dmp_.constants;
  const double tau = dmp_.tau;
  // Eq. 4 for both forcing terms, f = (x / sum psi) W^T psi, over the kernels within 1e-12 of
  // the largest only (the others change f by less than N * 1e-12 relative).
  double sum = 0.0;
  const Basis::KernelRange active = dmp_.basis.active_kernels(x, psi_.data(), sum, kernel_hint_);
  double f[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (Eigen::Index i = active.first; i < active.first + active.count; ++i) {
    const double* w = weights_.data() + 6 * i;
    for (int c = 0; c < 6; ++c) f[c] += psi_(i) * w[c];
  }
  const double scale = x / sum;
  const Eigen::Vector3d f_p(scale * f[0], scale * f[1], scale * f[2]);
  const Eigen::Vector3d f_o(scale * f[3], scale * f[4], scale * f[5]);
  // The transformation systems (position, Eq. 1), 1 / tau once for both.
  const double inv_tau = 1.0 / tau;
  zdot = position_acceleration(dmp_.formulation, p, z, dmp_.goal_p, f_p, inv_tau, k);
  etadot = orientation_acceleration(dmp_.formulation, q, eta, dmp_.goal_o, f_o, inv_tau, k);
}

void DmpRunner::step(double dt) {
  if (integrator_ == Integrator::rk4) {
    step_rk4(dt);
  } else {
    step_euler(dt);
  }
  // qexp and the product are unit to rounding; renormalizing keeps a long run from drifting.
  state_.q.normalize();
  state_.x = phase(state_.t, dmp_.tau, dmp_.constants.alpha_x);
  accelerations(state_.x, state_.p, state_.z, state_.q, state_.eta, zdot_, etadot_);
}

void DmpRunner::step_euler(double dt) {
  // Explicit Euler from the old state; zdot_ and etadot_ hold the derivatives there.
  const double tau = dmp_.tau;
  state_.p += (dt / tau) * state_.z;  // tau dy/dt = z
  state_.z += dt * zdot_;
  state_.q = qexp((dt / (2.0 * tau)) * state_.eta) * state_.q;  // Eq. 11, normalized in step()
  state_.eta += dt * etadot_;
  state_.t += dt;
}

DmpRunner::Slopes DmpRunner::stage(double t, double h, const Slopes& previous) {
  // The stage at time t reached from the step's start by h times the previous stage's slopes;
  // its orientation lives in the chart q = from_rotation_vector(sigma) * q_n.
  const DmpState& s = state_;
  const double tau = dmp_.tau;
  const Eigen::Vector3d z = s.z + h * previous.z;
  const Eigen::Vector3d sigma = h * previous.sigma;
  const Eigen::Vector3d eta = s.eta + h * previous.eta;
  Slopes out;
  accelerations(phase(t, tau, dmp_.constants.alpha_x), s.p + h * previous.p, z,
                from_rotation_vector(sigma) * s.q, eta, out.z, out.eta);  // log ignores |q|
  out.p = z / tau;
  out.sigma = dexp_inverse(sigma, eta / tau);
  return out;
}

void DmpRunner::step_rk4(double dt) {
  // Classical RK4 on (y, z) and RKMK4 on (q, eta); the first stage's slopes are the cached
  // derivatives at the current state (dexp^-1 at sigma = 0 is the identity).
  const double tau = dmp_.tau;
  const double half = 0.5 * dt;
  const Slopes k1{state_.z / tau, zdot_, state_.eta / tau, etadot_};
  const Slopes k2 = stage(state_.t + half, half, k1);
  const Slopes k3 = stage(state_.t + half, half, k2);
  const Slopes k4 = stage(state_.t + dt, dt, k3);
  const auto combine = [dt](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    return Eigen::Vector3d((dt / 6.0) * (a + 2.0 * b + 2.0 * c + d));
  };
  state_.p += combine(k1.p, k2.p, k3.p, k4.p);
  state_.z += combine(k1.z, k2.z, k3.z, k4.z);
  // Normalized in step().
  state_.q = from_rotation_vector(combine(k1.sigma, k2.sigma, k3.sigma, k4.sigma)) * state_.q;
  state_.eta += combine(k1.eta, k2.eta, k3.eta, k4.eta);
  state_.t += dt;
}

double step_towards(double t, double end, double dt) {
  const double remaining = end - t;
  // Each of the end / dt additions that made t rounds by up to eps |end| / 2: what is left
  // below (a multiple of) their sum, or below 1e-9 dt, is that rounding, not a step (16650 steps
  // of 1 ms leave 3e-11 s of 16.65).
  const double rounding =
      std::max(kTimeRoundingShare * dt,
               4.0 * (std::abs(end) / dt) * std::numeric_limits<double>::epsilon() * std::abs(end));
  if (remaining <= rounding) return 0.0;
  return remaining < dt + rounding ? remaining : dt;
}

CartesianDmp apply_overrides(const CartesianDmp& dmp, const Overrides& overrides) {
  CartesianDmp out = dmp;
  const auto finite = [](const Eigen::Vector3d& v, const char* what) {
    if (!v.allFinite()) throw UsageError(std::string(what) + " is not finite");
    return v;
  };
  if (overrides.goal_p) out.goal_p = finite(*overrides.goal_p, "new goal position");
  if (overrides.p0) out.p0 = finite(*overrides.p0, "new start position");
  if (overrides.q0) out.q0 = unit_or_throw(*overrides.q0, "new start orientation");
  if (overrides.goal_o) out.goal_o = unit_or_throw(*overrides.goal_o, "new goal orientation");
  if ((overrides.goal_o || overrides.q0) && qdot(out.goal_o, out.q0) < 0.0) {
    out.goal_o.coeffs() = -out.goal_o.coeffs();  // same orientation, the start's hemisphere
  }
  if (overrides.goal_o || overrides.q0) {
    // The formulation's spatial scaling of the orientation forcing term, folded into the weights
    // (f is linear in them), so that the result is again a DMP whose weights belong to its own
    // start and goal. (1, 1, 1) for the default formulation: its weights stay as they are.
    const Eigen::Vector3d scale =
        orientation_forcing_scale(dmp.formulation, dmp.q0, dmp.goal_o, out.q0, out.goal_o);
    if ((scale.array() != 1.0).any()) out.weights_o = out.weights_o * scale.asDiagonal();
  }
  if (overrides.tau) {
    check_positive(*overrides.tau, "new tau");
    // z(0) = tau v0 and eta(0) = tau omega0 stay the same, so the motion keeps its path and only
    // its time scale changes.
    const double ratio = dmp.tau / *overrides.tau;
    out.v0 *= ratio;
    out.omega0_world *= ratio;
    out.tau = *overrides.tau;
  }
  return out;
}

Trajectory rollout(const CartesianDmp& dmp, const RunOptions& options, const Overrides& overrides) {
  check_positive(options.dt, "dt");
  DmpRunner runner(apply_overrides(dmp, overrides), options.integrator);
  const CartesianDmp& run = runner.dmp();
  const double end = options.end_time.value_or(run.tau);
  check_positive(end, "end time");
  check_stable_step(options.dt, run, options.integrator);
  const double horizon =
      options.until_converged ? std::max(end, options.convergence.max_time_factor * run.tau) : end;
  if (horizon / options.dt > kMaxSamples) {
    throw UsageError("dt " + num(options.dt) + " s over " + num(horizon) +
                     " s would give more than " + num(kMaxSamples) + " samples; use a larger dt");
  }
  const ConvergenceOptions& conv = options.convergence;
  if (options.until_converged) check_positive(conv.max_time_factor, "max time factor");

  std::vector<DmpState> states;
  std::vector<Eigen::Vector3d> accelerations;
  std::vector<Eigen::Vector3d> angular_accelerations;
  const auto record = [&] {
    states.push_back(runner.state());
    accelerations.push_back(runner.acceleration());
    angular_accelerations.push_back(runner.angular_acceleration_world());
  };
  const double dt = options.dt;
  states.reserve(static_cast<std::size_t>(end / dt) + 2);
  // The time stamps written are t_k = k dt exactly, and the end time for the last (shortened)
  // step, not the runner's sum of steps (1.9989999999998906 for 1.999).
  std::vector<double> times;
  times.reserve(states.capacity());
  record();
  times.push_back(0.0);
  for (double h; (h = step_towards(runner.state().t, end, dt)) > 0.0;) {
    runner.step(h);
    record();
    times.push_back(static_cast<double>(times.size()) * dt);
  }
  times.back() = times.size() > 1 ? end : 0.0;  // the last step ends at the end time
  if (options.until_converged) {
    const auto converged = [&](const DmpState& s) {
      return (run.goal_p - s.p).norm() <= conv.position_tol &&
             distance(s.q, run.goal_o) <= conv.orientation_tol &&
             s.z.norm() / run.tau <= conv.velocity_tol &&
             s.eta.norm() / run.tau <= conv.angular_velocity_tol;
    };
    const double max_time = conv.max_time_factor * run.tau;
    for (double k = 1.0; !converged(runner.state()) && runner.state().t + dt <= max_time;
         k += 1.0) {
      runner.step(dt);
      record();
      times.push_back(end + k * dt);
    }
  }

  const auto count = static_cast<Eigen::Index>(states.size());
  Trajectory out;
  out.name = run.name;
  out.query = run.query;
  out.ts.resize(count);
  out.ps.resize(count, 3);
  out.qs.resize(states.size());
  MatrixX3 vs(count, 3);
  MatrixX3 as(count, 3);
  MatrixX3 omegas(count, 3);
  MatrixX3 domegas(count, 3);
  for (Eigen::Index j = 0; j < count; ++j) {
    const DmpState& s = states[static_cast<std::size_t>(j)];
    out.ts(j) = times[static_cast<std::size_t>(j)];
    out.ps.row(j) = s.p.transpose();
    out.qs[static_cast<std::size_t>(j)] = s.q;
    vs.row(j) = (s.z / run.tau).transpose();
    as.row(j) = accelerations[static_cast<std::size_t>(j)].transpose();
    omegas.row(j) = (s.eta / run.tau).transpose();
    domegas.row(j) = angular_accelerations[static_cast<std::size_t>(j)].transpose();
  }
  out.vs = std::move(vs);
  out.as = std::move(as);
  out.omegas_world = std::move(omegas);
  out.domegas_world = std::move(domegas);
  return out;
}

}  // namespace cdmp
