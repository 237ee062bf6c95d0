// Cartesian-space DMPs: the phase system, the Gaussian basis, the position transformation system
// (per axis, Ude et al. 2010) and the unit-quaternion orientation system (Kramberger et al. 2016,
// Eqs. 1-5, after Ude et al. 2014), fitted to a demonstration (cdmp/fit.hpp) and integrated on
// S^3 (Eq. 11, cdmp/rollout.hpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cdmp/formulation.hpp"
#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// Constants of the transformation and phase systems; defaults are the JSI group's.
struct DmpConstants {
  double alpha_z = 48.0;  ///< Eqs. 1 and position: damping
  double beta_z = 12.0;   ///< alpha_z / 4: critical damping
  double alpha_x = 2.0;   ///< Eq. 3: phase decay
};

/// The phase x(t) = exp(-alpha_x t / tau), the solution of Eq. 3 with x(0) = 1 (also Eq. 20).
/// t is measured from the start of the movement.
double phase(double t, double tau, double alpha_x);

/// Gaussian kernels on the phase (Eq. 5): psi_i(x) = exp(-h_i (x - c_i)^2) with
/// c_i = exp(-alpha_x (i-1)/(N-1)), h_i = 1/(c_{i+1} - c_i)^2, h_N = h_{N-1}.
///
/// Invariant: at least 2 kernels, centers and widths of the same size, all finite, widths > 0.
class Basis {
 public:
  Basis() = default;
  /// The basis of Eq. 5 for N >= 2 kernels. Throws UsageError for N < 2 or alpha_x <= 0.
  Basis(int n, double alpha_x);
  /// A basis read from a file. Throws DataError (no place; the reader adds it) unless centers and
  /// widths have the same size >= 2, are finite and every width is > 0.
  Basis(Eigen::VectorXd centers, Eigen::VectorXd widths);

  int size() const { return static_cast<int>(centers_.size()); }
  const Eigen::VectorXd& centers() const { return centers_; }  ///< (N) c_i
  const Eigen::VectorXd& widths() const { return widths_; }    ///< (N) h_i

  /// out(i) = psi_i(x) x / sum_j psi_j(x): one row of the regression matrix of Eq. 25, so that
  /// f(x) = out . w (Eq. 4) and r(x) = out . v (Eq. 21). `out` must have size N; no allocation.
  /// The normalization is computed with the largest exponent factored out, so it stays finite
  /// for phases far outside the centers (x -> 0 long after tau), where every psi_i underflows.
  void regressors(double x, Eigen::Ref<Eigen::VectorXd> out) const;

  /// The kernels [first, first + count) that active_regressors() wrote.
  struct KernelRange {
    Eigen::Index first = 0;
    Eigen::Index count = 0;
  };

  /// The regressors of regressors() with the kernels whose exponent of Eq. 5 is more than
  /// kLogKernelCutoff below the largest one left out (psi_i < 1e-12 max psi, as fit.cpp does):
  /// each row differs from regressors() by less than N * 1e-12 relative. Writes out(i) for the
  /// returned range only (zeros for the left-out kernels inside it) and leaves the rest of `out`
  /// untouched, so f(x) = out.segment(first, count) . w.middleRows(first, count). For a basis with
  /// strictly decreasing centers (every Eq. 5 basis) only the kernels near x are looked at
  /// (bisection, then outwards while a bound says a kernel further out may still count); otherwise
  /// every kernel. `out` must have size N; no allocation.
  KernelRange active_regressors(double x, Eigen::Ref<Eigen::VectorXd> out) const;

  /// The kernels of active_regressors() before the normalization, for callers that fold it into
  /// their own sums (Eq. 4: f(x) = (x / sum) * sum_i w_i psi(i)): writes psi(i) = psi_i(x) /
  /// max_j psi_j(x) for the returned range (zeros for the left-out kernels inside it) and returns
  /// their sum in `sum` (>= 1). `hint` (in and out) is a kernel index, kept by the caller between
  /// calls: the search for x starts there, so phases that move slowly (the steps of a rollout,
  /// the samples of a demo) cost a step or two instead of a bisection. Any value is correct, a
  /// far one only slower; 0 to start. `psi` must hold N values; no allocation.
  KernelRange active_kernels(double x, double* psi, double& sum, Eigen::Index& hint) const;

  /// log(1e-12): kernels this far below the largest exponent are left out by active_regressors.
  static constexpr double kLogKernelCutoff = -27.631021115928547;

 private:
  void init_bounds();
  // active_kernels() for k, the first center <= x (N when none is): the kernels on both sides.
  KernelRange kernels_around(double x, Eigen::Index k, double* psi, double& sum) const;

  Eigen::VectorXd centers_;
  Eigen::VectorXd widths_;
  bool decreasing_ = false;    // centers strictly decreasing: active_regressors can bisect
  Eigen::VectorXd min_below_;  // (N) min_{j <= i} h_j: bounds the exponents of kernels 0..i
  Eigen::VectorXd min_above_;  // (N) min_{j >= i} h_j: bounds the exponents of kernels i..N-1
  // windows_[k] for 1 <= k <= N-1: the kernels that can be within the cutoff for a phase with
  // c_{k-1} > x >= c_k (empty when not computed: then the outward search is used).
  std::vector<KernelRange> windows_;
};

/// A Cartesian DMP. In the default formulation (cdmp/formulation.hpp), position per axis:
/// tau dz/dt = alpha_z (beta_z (g - y) - z) + f_p(x), tau dy/dt = z. Orientation (Eqs. 1, 2):
/// tau d(eta)/dt = alpha_z (beta_z 2 log(g_o * conj(q)) - eta) + f_o(x), tau dq/dt = 1/2 eta * q,
/// with eta = tau omega_world and the half-angle log taken the shorter way (qlog_short), so the
/// sign of g_o does not change the motion.
/// Forcing terms f(x) = sum_i w_i psi_i(x) x / sum_i psi_i(x) (Eq. 4, D_o = I).
struct CartesianDmp {
  std::string name;       ///< the demo it was fitted to, or the query it was generalized for
  Eigen::VectorXd query;  ///< the task parameters of that demo or query (may be empty)
  /// The transformation systems (cdmp/transformation.hpp); the ones above are the default's.
  Formulation formulation = kDefaultFormulation;
  DmpConstants constants;
  Basis basis;
  double tau = 1.0;                                  ///< Eq. 27: t_T - t_1, seconds
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();      ///< start position, m
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();      ///< start velocity, m/s (z(0) = tau v0)
  Eigen::Vector3d goal_p = Eigen::Vector3d::Zero();  ///< Eq. 27: g^p, m
  Quat q0 = quat_identity();                         ///< start orientation
  /// Start angular velocity, rad/s, world frame (eta(0) = tau omega0_world).
  Eigen::Vector3d omega0_world = Eigen::Vector3d::Zero();
  /// Eq. 27: g^o. A fitted DMP stores the last sample of the sign-continuous demonstration; an
  /// overridden goal is flipped into the start's hemisphere (cdmp/rollout.hpp).
  Quat goal_o = quat_identity();
  MatrixX3 weights_p;  ///< (N x 3) w^p
  MatrixX3 weights_o;  ///< (N x 3) w^o
};

}  // namespace cdmp
