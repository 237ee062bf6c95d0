// Time derivatives of sampled trajectories on possibly non-uniform time stamps: finite
// differences for positions, differences of the log on S^3 for orientations (never of quaternion
// components).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

/// Points of the stencils below: first derivative 3; second derivative 5 inside and 4 at the two
/// first and the two last samples (second-order accurate on any grid).
inline constexpr Eigen::Index kFirstStencil = 3;
inline constexpr Eigen::Index kSecondStencilInner = 5;
inline constexpr Eigen::Index kSecondStencilEdge = 4;

/// First derivative of ys (T x 3) sampled at ts (T, strictly increasing), T >= 3.
/// Three-point Lagrange stencils on the actual (non-uniform) steps: central (j-1, j, j+1) inside,
/// one-sided (0, 1, 2) and (T-3, T-2, T-1) at the ends. Second-order accurate on any grid.
/// Throws DataError for T < 3, mismatched sizes or non-increasing time.
MatrixX3 first_derivative(const Eigen::VectorXd& ts, const MatrixX3& ys);

/// Second derivative of ys (T x 3) sampled at ts (T), T >= 4. Five-point stencils
/// (j-2 .. j+2) inside, four-point one-sided or off-centre stencils at the two first and two last
/// samples. Second-order accurate on any grid (a three-point stencil is only first order when
/// neighbouring steps differ). Throws DataError like first_derivative for T < 4.
MatrixX3 second_derivative(const Eigen::VectorXd& ts, const MatrixX3& ys);

/// Angular velocity and acceleration in the world frame (rad/s, rad/s^2), each T x 3.
struct AngularDerivatives {
  MatrixX3 omegas_world;   ///< (T x 3)
  MatrixX3 domegas_world;  ///< (T x 3)
};

/// Angular velocity and acceleration of the orientations qs sampled at ts, T >= 4, world frame
/// (d/dt q = 1/2 (0, omega_world) * q, Eq. 6). At each sample j the neighbours of its stencil are
/// mapped to full-angle rotation vectors r_k = 2 qlog_short(q_k * conj(q_j)) (zero at k = j), and
/// omega_world(t_j) = r'(t_j), domega_world(t_j) = r''(t_j) with the stencils of first_derivative
/// and second_derivative; both identities hold exactly because r(t_j) = 0. The central
/// three-point case is the usual omega_j ~ (r_{j+1} - r_{j-1}) / (t_{j+1} - t_{j-1}) corrected
/// for unequal steps. Second-order accurate on any grid; invariant to the sign of every q_k.
/// Neighbouring samples must be less than pi apart. Throws DataError for T < 4.
AngularDerivatives angular_derivatives(const Eigen::VectorXd& ts, const std::vector<Quat>& qs);

/// Whether the time stamps ts lie on an even grid up to the rounding of written stamps: every
/// t_j within 1e-6 of a step of t_0 + j (t_T - t_0) / (T - 1). A clock's jitter (1e-3 of a step
/// and more) is not even. On an even grid the derivatives above and the smoother
/// (cdmp/smoothing.hpp) use the weights of the exact grid, computed once, for every sample.
bool evenly_spaced(const Eigen::VectorXd& ts);

namespace detail {
/// The weights of the stencils above on the uniform grid of step dt, from the nominal nodes
/// (k - at) dt of the stencil in which the sample is point `at`.
struct UniformStencilWeights {
  explicit UniformStencilWeights(double dt);
  /// Column `at`: the 4-point second-derivative stencil of the two first and two last samples.
  Eigen::Matrix<double, kSecondStencilEdge, kSecondStencilEdge> second_edge;
  Eigen::Matrix<double, kSecondStencilInner, 1> second_inner;  ///< the centred 5-point stencil
  Eigen::Matrix<double, kFirstStencil, kFirstStencil> first;   ///< column `at`, as second_edge
};
}  // namespace detail

/// The stencils of angular_derivatives on a grid the caller states is uniform, t_j = t_0 + j dt
/// up to rounding, for fits that go one sample at a time (fit_orientation, cdmp/fit.hpp): their
/// weights are computed once from the nominal grid (k dt) instead of at every sample from the time
/// stamps, with which they agree to the last bits. The samples past the orientations given are at
/// rest at the last of them: a trajectory held at its end.
class UniformAngularStencils {
 public:
  /// A grid of `count` >= 4 samples at steps dt > 0. Throws UsageError otherwise.
  UniformAngularStencils(Eigen::Index count, double dt);

  Eigen::Index size() const { return count_; }

  /// omega_world and domega_world at sample j (0 <= j < size()) as angular_derivatives computes
  /// them, from the first qs.size() >= 1 samples (sample i >= qs.size() is qs.back()). No
  /// allocation.
  void at(const std::vector<Quat>& qs, Eigen::Index j, Eigen::Vector3d& omega,
          Eigen::Vector3d& domega) const;

  /// Whether both stencils of sample j lie past the first `held` samples, in the stretch at
  /// rest: at() gives every such sample the same derivatives.
  bool at_rest(Eigen::Index j, Eigen::Index held) const;

 private:
  Eigen::Index count_;
  detail::UniformStencilWeights weights_;
};

/// Weights of the Lagrange finite-difference stencil for the derivative of order `order` at `z`
/// from samples at `xs` (Fornberg 1988): f^(order)(z) ~ sum_k out(k) f(xs(k)). Needs
/// xs.size() > order, distinct xs; `out` must have the size of xs. No allocation for stencils of
/// up to 8 points.
void stencil_weights(double z, const Eigen::Ref<const Eigen::VectorXd>& xs, int order,
                     Eigen::Ref<Eigen::VectorXd> out);

}  // namespace cdmp
