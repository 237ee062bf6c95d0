#include "cdmp/orientation_method.hpp"

#include <algorithm>

#include "cdmp/error.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/min_jerk.hpp"
#include "cdmp/quaternion.hpp"

namespace cdmp {

namespace {

// The weight rising over the end window of the query: 0 before it, 1 at tau.
double end_weight(const OrientationQuery& q, double t) {
  return min_jerk((t - (q.out.tau - q.window)) / q.window);
}

const CartesianDmp& nearest_dmp(const OrientationQuery& q) {
  return q.db.demo_dmp(q.neighbours[q.nearest].index);
}

}  // namespace


const OrientationMethod& orientation_method(GeneralizeMethod method) {
  static const OrientationMethod paper{paper_difference_vectors, paper_orientation};
  static const OrientationMethod naive{nullptr, naive_orientation};
  switch (method) {
    case GeneralizeMethod::paper:
      return paper;
    case GeneralizeMethod::naive:
      return naive;
  }
  throw UsageError("orientation_method: unknown method");
}

MatrixX3 paper_difference_vectors(const OrientationQuery& q, std::size_t neighbour) {
  const PreparedDatabase::Demo& d = q.db.demo(q.neighbours[neighbour].index);
  const double to_k = nearest_dmp(q).tau / d.dmp.tau;
  MatrixX3 rs(d.ts.size(), 3);
  for (Eigen::Index j = 0; j < d.ts.size(); ++j) {
    rs.row(j) = log_difference(d.qs[static_cast<std::size_t>(j)], q.rollout_k.at(d.ts(j) * to_k))
                    .transpose();  // Eq. 19
  }
  return rs;
}

OrientationSamples paper_orientation(const OrientationQuery& q,
                                     const Eigen::Ref<const Eigen::MatrixXd>& v) {
  const CartesianDmp& out = q.out;
  const double alpha_x = q.db.options().fit.constants.alpha_x;
  const auto count = static_cast<std::size_t>(q.ts.size());
  OrientationSamples s{std::vector<Quat>(count), std::vector<Quat>(count), MatrixX3(count, 3)};
  Eigen::VectorXd phi(out.basis.size());
  // Eq. 21 makes r(x) proportional to x: at tau (x = exp(-alpha_x)) the fitted r(x) neither
  // equals the difference of the goals nor is at rest, and a DMP re-fitted to it would be
  // driven on after tau. In the last part of [0, tau], r(x) is therefore blended into the
  // constant r_end = qlog_short(g * conj(q_k(tau_k))), so the trajectory ends exactly at the
  // generalized goal and as much at rest as the nearest demo's own DMP.
  const double to_k = nearest_dmp(q).tau / out.tau;
  const Eigen::Vector3d r_end = log_difference(out.goal_o, q.rollout_k.qs.back());
  for (Eigen::Index j = 0; j < q.ts.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const Basis::KernelRange k = out.basis.active_regressors(phase(q.ts(j), out.tau, alpha_x), phi);
    const Eigen::Vector3d r =
        v.middleRows(k.first, k.count).transpose() * phi.segment(k.first, k.count);  // Eq. 21
    const Quat q_k = q.rollout_k.at(q.ts(j) * to_k);
    s.qs[ju] = qexp(r) * q_k;  // Eq. 26
    s.rs.row(j) = r.transpose();
    const double m = end_weight(q, q.ts(j));
    s.blended[ju] = m == 0.0 ? s.qs[ju] : qexp(r + m * (r_end - r)) * q_k;
  }
  make_sign_continuous(s.qs);
  return s;
}

OrientationSamples naive_orientation(const OrientationQuery& q,
                                     const Eigen::Ref<const Eigen::MatrixXd>& /*fitted*/) {
  const std::vector<lwr::Neighbour>& nb = q.neighbours;
  const auto count = static_cast<std::size_t>(q.ts.size());
  OrientationSamples s{std::vector<Quat>(count), std::vector<Quat>(count), MatrixX3(0, 3)};
  std::vector<PreparedDatabase::Rollout> scratch(nb.size());
  std::vector<const PreparedDatabase::Rollout*> rollouts;
  for (std::size_t i = 0; i < nb.size(); ++i) {
    rollouts.push_back(i == q.nearest ? &q.rollout_k : &q.db.rollout_of(nb[i].index, scratch[i]));
  }
  std::vector<Quat> at_phase(nb.size());
  for (Eigen::Index j = 0; j < q.ts.size(); ++j) {
    for (std::size_t i = 0; i < nb.size(); ++i) {
      at_phase[i] = rollouts[i]->at(q.ts(j) * q.db.demo_dmp(nb[i].index).tau / q.out.tau);
    }
    s.qs[static_cast<std::size_t>(j)] = lwr::normalized_component_mean(at_phase, q.coefficients);
  }
  // The normalized mean ends near, not at, the generalized goal: a constant rotation fading in
  // over the last part moves its end there.
  const Eigen::Vector3d e_end = log_difference(q.out.goal_o, s.qs.back());
  for (Eigen::Index j = 0; j < q.ts.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    s.blended[ju] = qexp(end_weight(q, q.ts(j)) * e_end) * s.qs[ju];
  }
  make_sign_continuous(s.qs);
  return s;
}

}  // namespace cdmp
