// Time derivatives of sampled trajectories on possibly non-uniform time stamps: finite
// differences for positions, differences of the log on S^3 for orientations (never of quaternion
// components).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cdmp/quaternion.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp {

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

/// Weights of the Lagrange finite-difference stencil for the derivative of order `order` at `z`
/// from samples at `xs` (Fornberg 1988): f^(order)(z) ~ sum_k out(k) f(xs(k)). Needs
/// xs.size() > order, distinct xs; `out` must have the size of xs. No allocation for stencils of
/// up to 8 points.
void stencil_weights(double z, const Eigen::Ref<const Eigen::VectorXd>& xs, int order,
                     Eigen::Ref<Eigen::VectorXd> out);

}  // namespace cdmp
