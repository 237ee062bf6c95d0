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

// A grid whose time stamps all lie within this share of a step of t_0 + j step, step =
// (t_T - t_0) / (T - 1), is evenly spaced (evenly_spaced): the weights of the exact grid serve
// all its samples, which changes a result by less than this share of the signal's change over a
// step. A deviation this small is the rounding of the stamps as written, not timing: 10
// significant digits over 16 s leave the data/robotasks stamps 2e-7 of their 60 Hz step off the
// grid, while a real clock's jitter is 1e-3 of a step and more.
constexpr double kEvenGridTolerance = 1e-6;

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

// The step of an even grid, (t_T - t_0) / (T - 1).
double grid_step(const Eigen::VectorXd& ts) {
  return (ts(ts.size() - 1) - ts(0)) / static_cast<double>(ts.size() - 1);
}

// Derivative of order `order` of ys at every sample with the stencils above: on an even grid
// (evenly_spaced) with the nominal grid's weights, computed once (detail::UniformStencilWeights),
// else with each sample's own from its time stamps.
MatrixX3 differentiate(const Eigen::VectorXd& ts, const MatrixX3& ys, int order) {
  const Eigen::Index count = ts.size();
  MatrixX3 out(count, 3);
  const bool even = evenly_spaced(ts);
  const detail::UniformStencilWeights uniform(even ? grid_step(ts) : 1.0);
  Eigen::Matrix<double, kMaxStencilPoints, 1> weights;
  for (Eigen::Index j = 0; j < count; ++j) {
    const Eigen::Index points = order == 1 ? kFirstStencil : second_stencil_points(j, count);
    const Eigen::Index lo = stencil_start(j, count, points);
    auto w = weights.head(points);
    if (!even) {
      stencil_weights(ts(j), ts.segment(lo, points), order, w);
    } else if (order == 1) {
      w = uniform.first.col(j - lo);
    } else if (points == kSecondStencilInner) {
      w = uniform.second_inner;
    } else {
      w = uniform.second_edge.col(j - lo);
    }
    out.row(j) = w.transpose() * ys.middleRows(lo, points);
  }
  return out;
}

// r_kj = 2 qlog_short(q_k * conj(q_j)) (rotation_vector) for the stencils of angular_derivatives,
// which visit j = 0, 1, ... in turn: a pair at most two samples apart is taken once, as
// r_{i+d,i} (d = 1, 2), and r_{i,i+d} = -r_{i+d,i} (the conjugate's log; the two products differ
// only by rounding), so that a centred stencil costs two logs instead of five; r_jj = 0; the
// farther pairs of the stencils at the ends are taken as they come.
class PairLogs {
 public:
  explicit PairLogs(const std::vector<Quat>& qs) : qs_(qs) {}

  Eigen::Vector3d relative(Eigen::Index k, Eigen::Index j) {
    if (k == j) return Eigen::Vector3d::Zero();
    const Eigen::Index i = std::min(k, j);
    const Eigen::Index d = std::max(k, j) - i;
    if (d > kCached) return direct(k, j);
    Slot& slot = slots_[static_cast<std::size_t>(i % kSlots)];
    if (slot.index != i) {
      slot.index = i;
      slot.have = 0;
    }
    if ((slot.have & (1 << d)) == 0) {
      slot.steps[d - 1] = direct(i + d, i);
      slot.have |= 1 << d;
    }
    return k > j ? slot.steps[d - 1] : Eigen::Vector3d(-slot.steps[d - 1]);
  }

 private:
  static constexpr Eigen::Index kCached = 2;  // the centred 5-point stencil's reach
  // Slots by the pair's first sample: a stencil at j reaches back to j - 3 at most.
  static constexpr Eigen::Index kSlots = 8;
  struct Slot {
    Eigen::Index index = -1;
    int have = 0;  // bit d: steps[d - 1] is set
    Eigen::Vector3d steps[kCached];
  };

  Eigen::Vector3d direct(Eigen::Index k, Eigen::Index j) const {
    return rotation_vector(
        qmul(qs_[static_cast<std::size_t>(k)], qconj(qs_[static_cast<std::size_t>(j)])));
  }

  const std::vector<Quat>& qs_;
  Slot slots_[kSlots];
};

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

  // The weights of sample j's stencils from the time stamps around it.
  void weigh(const Eigen::VectorXd& ts, Eigen::Index j) {
    stencil_weights(ts(j), ts.segment(lo, points), 2, w2.head(points));
    stencil_weights(ts(j), ts.segment(lo1, kFirstStencil), 1, w1.head(kFirstStencil));
  }

  // The same on a uniform grid, from its weights.
  void weigh(const detail::UniformStencilWeights& uniform, Eigen::Index j) {
    if (points == kSecondStencilInner) {
      w2.head(kSecondStencilInner) = uniform.second_inner;
    } else {
      w2.head(kSecondStencilEdge) = uniform.second_edge.col(j - lo);
    }
    w1.head(kFirstStencil) = uniform.first.col(j - lo1);
  }

  // omega_world and domega_world at sample j from the neighbours of its stencil mapped to
  // full-angle rotation vectors r(k) = r_kj = 2 qlog_short(q_k * conj(q_j)) in the chart at q_j
  // (zero at k = j). q(t) = from_rotation_vector(r(t)) * q_j with r(t_j) = 0, so
  // omega_world(t_j) = r'(t_j) and, since the correction of omega = J(r) r' is
  // 1/2 r x r' + O(|r|^2), domega(t_j) = r''(t_j).
  template <class Relative>
  void apply(const Relative& r, Eigen::Vector3d& omega, Eigen::Vector3d& domega) const {
    Eigen::Matrix<double, kMaxStencilPoints, 3> rs;
    for (Eigen::Index k = 0; k < points; ++k) rs.row(k) = r(lo + k).transpose();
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
  // On an even grid the nominal grid's weights, computed once, as in differentiate.
  const bool even = evenly_spaced(ts);
  const detail::UniformStencilWeights uniform(even ? grid_step(ts) : 1.0);
  Stencils stencils;
  PairLogs pairs(qs);
  Eigen::Vector3d omega, domega;
  for (Eigen::Index j = 0; j < count; ++j) {
    stencils.place(j, count);
    if (even) {
      stencils.weigh(uniform, j);
    } else {
      stencils.weigh(ts, j);
    }
    stencils.apply([&](Eigen::Index k) { return pairs.relative(k, j); }, omega, domega);
    out.omegas_world.row(j) = omega.transpose();
    out.domegas_world.row(j) = domega.transpose();
  }
  return out;
}

bool evenly_spaced(const Eigen::VectorXd& ts) {
  const Eigen::Index count = ts.size();
  if (count < 2) return true;
  const double step = grid_step(ts);
  for (Eigen::Index j = 0; j < count; ++j) {
    if (!(std::abs(ts(j) - (ts(0) + static_cast<double>(j) * step)) <= kEvenGridTolerance * step)) {
      return false;
    }
  }
  return true;
}

namespace detail {

UniformStencilWeights::UniformStencilWeights(double dt) {
  // The weights at 0 of the nodes (k - at) dt: the stencil in which the sample is point `at`.
  const auto weights = [dt](Eigen::Index points, Eigen::Index at, int order, auto&& out) {
    Eigen::Matrix<double, kMaxStencilPoints, 1> nodes;
    for (Eigen::Index k = 0; k < points; ++k) nodes(k) = static_cast<double>(k - at) * dt;
    stencil_weights(0.0, nodes.head(points), order, out);
  };
  for (Eigen::Index at = 0; at < kSecondStencilEdge; ++at)
    weights(kSecondStencilEdge, at, 2, second_edge.col(at));
  weights(kSecondStencilInner, kSecondStencilInner / 2, 2, second_inner);
  for (Eigen::Index at = 0; at < kFirstStencil; ++at) weights(kFirstStencil, at, 1, first.col(at));
}

}  // namespace detail

namespace {
// dt, once count and dt are fit for UniformAngularStencils (checked before its weights are made).
double checked_step(Eigen::Index count, double dt) {
  if (count < kSecondStencilEdge || !(dt > 0.0) || !std::isfinite(dt)) {
    throw UsageError("uniform angular stencils need at least " +
                     std::to_string(kSecondStencilEdge) + " samples and a step > 0, got " +
                     std::to_string(count) + " samples, step " + std::to_string(dt));
  }
  return dt;
}
}  // namespace

UniformAngularStencils::UniformAngularStencils(Eigen::Index count, double dt)
    : count_(count), weights_(checked_step(count, dt)) {}

void UniformAngularStencils::at(const std::vector<Quat>& qs, Eigen::Index j, Eigen::Vector3d& omega,
                                Eigen::Vector3d& domega) const {
  Stencils stencils;
  stencils.place(j, count_);
  stencils.weigh(weights_, j);
  const auto last = static_cast<Eigen::Index>(qs.size()) - 1;
  const Quat q_j_inv = qconj(qs[static_cast<std::size_t>(std::min(j, last))]);
  stencils.apply(
      [&](Eigen::Index k) {
        return rotation_vector(qmul(qs[static_cast<std::size_t>(std::min(k, last))], q_j_inv));
      },
      omega, domega);
}

bool UniformAngularStencils::at_rest(Eigen::Index j, Eigen::Index held) const {
  // Only the centred stencils: the ones at the end of the grid have other weights.
  Stencils stencils;
  stencils.place(j, count_);
  return stencils.points == kSecondStencilInner && stencils.lo >= held;
}

}  // namespace cdmp
