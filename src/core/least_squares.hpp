// Internal to the core library: the solve of the normal equations of Eq. 25 (fit.cpp: fit(),
// solve_weights and fit_orientation, the generalization's re-fit).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

namespace cdmp::detail {

/// Below this reciprocal condition number of the normal matrix, the weights are dominated by
/// rounding (double precision has 1e-16): the problem needs a ridge or fewer kernels.
inline constexpr double kMinReciprocalCondition = 1e-14;

/// Solves (X^T S X + lambda I) W = rhs by Cholesky, lambda = ridge * trace / N (FitOptions::ridge).
/// `normal` holds X^T S X in its lower triangle (the upper one is not read) and gets the ridge
/// added. Throws NumericalError(refused(rcond)) when it is singular or its reciprocal condition is
/// below kMinReciprocalCondition (rcond 0 when the factorization failed).
Eigen::MatrixXd solve_normal_equations(Eigen::MatrixXd& normal,
                                       const Eigen::Ref<const Eigen::MatrixXd>& rhs, double ridge,
                                       const std::function<std::string(double rcond)>& refused);

}  // namespace cdmp::detail
