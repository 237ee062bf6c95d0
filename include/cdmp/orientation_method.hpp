// The ways the orientation shape of a generalized movement is obtained from the neighbours of a
// query (Kramberger 2016, Sec. IV-B). A method may give targets at every neighbour's samples,
// which the pooled fit of Eq. 22 regresses beside the position's, and then samples the
// generalized orientation on the servo grid from the fitted weights; generalize()
// (cdmp/generalize.hpp) blends the result into the generalized start and re-fits a DMP to it.
// A new method is its function(s), one GeneralizeMethod value and one line of
// orientation_method(), the one place that dispatches on it.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "cdmp/dmp.hpp"
#include "cdmp/lwr.hpp"
#include "cdmp/prepared_database.hpp"

namespace cdmp {

/// How the orientation shape is generalized.
enum class GeneralizeMethod {
  /// The paper: difference vectors to the nearest demo's DMP (Eqs. 15, 18-20), their RBF weights
  /// by the kernel-weighted least squares of Eq. 22, q(x) = qexp(r(x)) * q_k(x) (Eq. 26).
  paper,
  /// The comparison the paper argues against (Sec. IV-B): kernel-weighted regression of the
  /// quaternion components of the demos' DMP trajectories at equal phase, then normalization.
  naive,
};

/// What an orientation method sees of one query. The referenced objects must outlive it.
struct OrientationQuery {
  const PreparedDatabase& db;
  const std::vector<lwr::Neighbour>& neighbours;  ///< the demos inside the kernel (Eq. 17)
  const Eigen::VectorXd& coefficients;  ///< (n) the coefficient model's, one per neighbour
  std::size_t nearest = 0;  ///< the position in `neighbours` of the nearest demo k (Eq. 15)
  const PreparedDatabase::Rollout& rollout_k;  ///< demo k's DMP rollout, q_k (Eqs. 16, 19)
  /// The generalized DMP as far as it is known: tau, goal_o, basis (Eqs. 28-31).
  const CartesianDmp& out;
  const Eigen::VectorXd& ts;  ///< (T) the servo grid over [0, out.tau]
  double window = 0.0;        ///< the blend window at the end, s (a share of out.tau)
};

/// The generalized orientation a method samples on the servo grid.
struct OrientationSamples {
  /// (T) at ts, sign-continuous: Eq. 26 for the paper's method, the normalized component mean
  /// for the naive one.
  std::vector<Quat> qs;
  /// (T) the same with its end blended over the window into the generalized goal out.goal_o
  /// (the start is blended by generalize()).
  std::vector<Quat> blended;
  /// (T x 3) the fitted curve at ts for a method that has one (the paper's r(x) of Eq. 21,
  /// half-angle, before blending); empty otherwise.
  MatrixX3 rs;
};

/// One orientation method.
struct OrientationMethod {
  /// The targets (T_i x 3) at the samples of neighbour i (its position in q.neighbours), which
  /// the pooled fit of Eq. 22 regresses beside the position's; null for a method without.
  MatrixX3 (*targets)(const OrientationQuery& q, std::size_t neighbour);
  /// The generalized orientation at q.ts from the pooled fit's weights of the targets (N x 3;
  /// empty when `targets` is null).
  OrientationSamples (*sample)(const OrientationQuery& q,
                               const Eigen::Ref<const Eigen::MatrixXd>& fitted);
};

/// The method `method`: the one dispatch point on GeneralizeMethod.
const OrientationMethod& orientation_method(GeneralizeMethod method);

/// The paper's targets: the difference vectors r_ij = qlog_short(q_ij * conj(q_k(x_ij)))
/// (Eq. 19, half-angle log) at neighbour i's own samples and phases (Eq. 20), q_k read at time
/// t_ij tau_k / tau_i of demo k's DMP rollout.
MatrixX3 paper_difference_vectors(const OrientationQuery& q, std::size_t neighbour);

/// The paper's orientation: r(x) of Eq. 21 from the fitted weights v (N x 3),
/// q(t) = qexp(r(x(t))) * q_k(t tau_k / tau) (Eq. 26). In the end window r(x) is blended into the
/// constant qlog_short(g * conj(q_k(tau_k))), so the trajectory ends at the generalized goal.
OrientationSamples paper_orientation(const OrientationQuery& q,
                                     const Eigen::Ref<const Eigen::MatrixXd>& v);

/// The naive orientation: the normalized component mean (Eq. 31 form) of the neighbours' DMP
/// rollouts at equal phase with the coefficients; a constant rotation fading in over the end
/// window moves its end onto the generalized goal. `fitted` is not used.
OrientationSamples naive_orientation(const OrientationQuery& q,
                                     const Eigen::Ref<const Eigen::MatrixXd>& fitted);

}  // namespace cdmp
