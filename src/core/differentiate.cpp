#include "cdmp/differentiate.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cdmp/error.hpp"

namespace cdmp {

namespace {

// Fixed bounds of the stencil tables, so that stencil_weights needs no heap.
constexpr int kMaxStencilPoints = 8;
constexpr int kMaxStencilOrder = 4;

void check_grid(const Eigen::VectorXd& ts, Eigen::Index rows, Eigen::Index min_samples,
                const char* what) {
  if (ts.size() != rows) {
    throw DataError("", std::string(what) + ": " + std::to_string(ts.size()) + " time stamps but " +
                            std::to_string(rows) + " samples");
  }
  if (ts.size() < min_samples) {
    throw DataError("", std::string(what) + " needs at least " + std::to_string(min_samples) +
                            " samples, got " + std::to_string(ts.size()));
  }
  for (Eigen::Index j = 1; j < ts.size(); ++j) {
    if (!(ts(j) > ts(j - 1))) {
      throw DataError("", std::string(what) + ": time does not increase at sample " +
                              std::to_string(j) + " (" + std::to_string(ts(j - 1)) + " then " +
                              std::to_string(ts(j)) + ")");
    }
  }
}

// First index of the stencil of `points` samples for sample j of T: centred where possible,
// shifted inwards at the ends.
Eigen::Index stencil_start(Eigen::Index j, Eigen::Index count, Eigen::Index points) {
  return std::clamp<Eigen::Index>(j - points / 2, 0, count - points);
}

Eigen::Index second_stencil_points(Eigen::Index j, Eigen::Index count) {
  const bool inner = j >= kSecondStencilInner / 2 && j + kSecondStencilInner / 2 < count;
  return inner ? kSecondStencilInner : kSecondStencilEdge;
}

// Derivative of order `order` of ys at every sample with the stencils above.
MatrixX3 differentiate(const Eigen::VectorXd& ts, const MatrixX3& ys, int order) {
  const Eigen::Index count = ts.size();
  MatrixX3 out(count, 3);
  Eigen::Matrix<double, kMaxStencilPoints, 1> weights;
  for (Eigen::Index j = 0; j < count; ++j) {
    const Eigen::Index points = order == 1 ? kFirstStencil : second_stencil_points(j, count);
    const Eigen::Index lo = stencil_start(j, count, points);
    auto w = weights.head(points);
    stencil_weights(ts(j), ts.segment(lo, points), order, w);
    out.row(j) = w.transpose() * ys.middleRows(lo, points);
  }
  return out;
}

// The stencils of angular_derivatives at one sample: where they lie and their weights.
struct Stencils {
  Eigen::Index points = 0;  // of the second-derivative stencil
  Eigen::Index lo = 0;      // its first sample
  Eigen::Index lo1 = 0;     // the first sample of the first-derivative stencil, inside it
  Eigen::Matrix<double, kMaxStencilPoints, 1> w2, w1;

  void place(Eigen::Index j, Eigen::Index count) {
    points = second_stencil_points(j, count);
    lo = stencil_start(j, count, points);
    lo1 = stencil_start(j, count, kFirstStencil);
  }

  // omega_world and domega_world at sample j, q(i) the orientation of sample i: the neighbours
  // of its stencil mapped to full-angle rotation vectors r_k = 2 qlog_short(q_k * conj(q_j)) in
  // the chart at q_j (zero at k = j). q(t) = from_rotation_vector(r(t)) * q_j with r(t_j) = 0, so
  // omega_world(t_j) = r'(t_j) and, since the correction of omega = J(r) r' is
  // 1/2 r x r' + O(|r|^2), domega(t_j) = r''(t_j).
  template <class Samples>
  void apply(const Samples& q, Eigen::Index j, Eigen::Vector3d& omega,
             Eigen::Vector3d& domega) const {
    Eigen::Matrix<double, kMaxStencilPoints, 3> rs;
    const Quat q_j_inv = qconj(q(j));
    for (Eigen::Index k = 0; k < points; ++k) {
      rs.row(k) = rotation_vector(qmul(q(lo + k), q_j_inv)).transpose();
    }
    domega = (w2.head(points).transpose() * rs.topRows(points)).transpose();
    omega =
        (w1.head(kFirstStencil).transpose() * rs.middleRows(lo1 - lo, kFirstStencil)).transpose();
  }
};

}  // namespace

void stencil_weights(double z, const Eigen::Ref<const Eigen::VectorXd>& xs, int order,
                     Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = xs.size();
  if (order < 0 || order > kMaxStencilOrder || n <= order || n > kMaxStencilPoints ||
      out.size() != n) {
    throw UsageError("stencil_weights: order " + std::to_string(order) + " from " +
                     std::to_string(n) +
                     " points is not supported (order <= " + std::to_string(kMaxStencilOrder) +
                     ", order < points <= " + std::to_string(kMaxStencilPoints) + ")");
  }
  // Fornberg's recursion (Math. Comp. 51, 1988): c[j][k] is the weight of point j for the k-th
  // derivative at z, built up one point at a time from the Lagrange polynomials.
  double c[kMaxStencilPoints][kMaxStencilOrder + 1] = {};
  double c1 = 1.0;
  double c4 = xs(0) - z;
  c[0][0] = 1.0;
  for (Eigen::Index i = 1; i < n; ++i) {
    const int top = static_cast<int>(std::min<Eigen::Index>(i, order));
    double c2 = 1.0;
    const double c5 = c4;
    c4 = xs(i) - z;
    for (Eigen::Index j = 0; j < i; ++j) {
      const double c3 = xs(i) - xs(j);
      c2 *= c3;
      if (j == i - 1) {
        for (int k = top; k >= 1; --k) {
          c[i][k] = c1 * (k * c[i - 1][k - 1] - c5 * c[i - 1][k]) / c2;
        }
        c[i][0] = -c1 * c5 * c[i - 1][0] / c2;
      }
      for (int k = top; k >= 1; --k) c[j][k] = (c4 * c[j][k] - k * c[j][k - 1]) / c3;
      c[j][0] = c4 * c[j][0] / c3;
    }
    c1 = c2;
  }
  for (Eigen::Index j = 0; j < n; ++j) out(j) = c[j][order];
}

MatrixX3 first_derivative(const Eigen::VectorXd& ts, const MatrixX3& ys) {
  check_grid(ts, ys.rows(), kFirstStencil, "first derivative");
  return differentiate(ts, ys, 1);
}

MatrixX3 second_derivative(const Eigen::VectorXd& ts, const MatrixX3& ys) {
  check_grid(ts, ys.rows(), kSecondStencilEdge, "second derivative");
  return differentiate(ts, ys, 2);
}

AngularDerivatives angular_derivatives(const Eigen::VectorXd& ts, const std::vector<Quat>& qs) {
  const auto count = static_cast<Eigen::Index>(qs.size());
  check_grid(ts, count, kSecondStencilEdge, "angular derivatives");
  AngularDerivatives out{MatrixX3(count, 3), MatrixX3(count, 3)};
  Stencils stencils;
  Eigen::Vector3d omega, domega;
  for (Eigen::Index j = 0; j < count; ++j) {
    stencils.place(j, count);
    stencil_weights(ts(j), ts.segment(stencils.lo, stencils.points), 2,
                    stencils.w2.head(stencils.points));
    stencil_weights(ts(j), ts.segment(stencils.lo1, kFirstStencil), 1,
                    stencils.w1.head(kFirstStencil));
    stencils.apply([&](Eigen::Index i) -> const Quat& { return qs[static_cast<std::size_t>(i)]; },
                   j, omega, domega);
    out.omegas_world.row(j) = omega.transpose();
    out.domegas_world.row(j) = domega.transpose();
  }
  return out;
}

UniformAngularStencils::UniformAngularStencils(Eigen::Index count, double dt) : count_(count) {
  if (count < kSecondStencilEdge || !(dt > 0.0) || !std::isfinite(dt)) {
    throw UsageError("uniform angular stencils need at least " +
                     std::to_string(kSecondStencilEdge) + " samples and a step > 0, got " +
                     std::to_string(count) + " samples, step " + std::to_string(dt));
  }
  // The weights at 0 of the nodes (k - at) dt: the stencil in which the sample is point `at`.
  const auto weights = [dt](Eigen::Index points, Eigen::Index at, int order, auto&& out) {
    Eigen::Matrix<double, kMaxStencilPoints, 1> nodes;
    for (Eigen::Index k = 0; k < points; ++k) nodes(k) = static_cast<double>(k - at) * dt;
    stencil_weights(0.0, nodes.head(points), order, out);
  };
  for (Eigen::Index at = 0; at < kSecondStencilEdge; ++at)
    weights(kSecondStencilEdge, at, 2, second_edge_.col(at));
  weights(kSecondStencilInner, kSecondStencilInner / 2, 2, second_inner_);
  for (Eigen::Index at = 0; at < kFirstStencil; ++at) weights(kFirstStencil, at, 1, first_.col(at));
}

void UniformAngularStencils::at(const std::vector<Quat>& qs, Eigen::Index j, Eigen::Vector3d& omega,
                                Eigen::Vector3d& domega) const {
  Stencils stencils;
  stencils.place(j, count_);
  if (stencils.points == kSecondStencilInner) {
    stencils.w2.head(kSecondStencilInner) = second_inner_;
  } else {
    stencils.w2.head(kSecondStencilEdge) = second_edge_.col(j - stencils.lo);
  }
  stencils.w1.head(kFirstStencil) = first_.col(j - stencils.lo1);
  const auto last = static_cast<Eigen::Index>(qs.size()) - 1;
  stencils.apply(
      [&](Eigen::Index i) -> const Quat& {
        return qs[static_cast<std::size_t>(std::min(i, last))];
      },
      j, omega, domega);
}

bool UniformAngularStencils::at_rest(Eigen::Index j, Eigen::Index held) const {
  // Only the centred stencils: the ones at the end of the grid have other weights.
  Stencils stencils;
  stencils.place(j, count_);
  return stencils.points == kSecondStencilInner && stencils.lo >= held;
}

}  // namespace cdmp
