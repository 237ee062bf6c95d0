#include "cdmp/lwr.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "cdmp/error.hpp"
#include "format_vector.hpp"

namespace cdmp::lwr {

namespace {

// Weiszfeld's weights c_i / d_i blow up when the iterate sits on a demo's orientation; below this
// half-angle distance (rad, far below any physical resolution) the iterate is taken to coincide.
constexpr double kCoincide = 1e-12;

using detail::format_vector;

}  // namespace

double tricube(double d) {
  // Eq. 17; d is a distance, so it is >= 0 for every valid input.
  if (!(d < 1.0)) return 0.0;
  const double a = 1.0 - d * d * d;
  return a * a * a;
}

QueryIndex::QueryIndex(const Eigen::MatrixXd& queries, Eigen::VectorXd scale)
    : scale_(std::move(scale)) {
  if (scale_.size() == 0) scale_ = Eigen::VectorXd::Ones(queries.rows());
  if (scale_.size() != queries.rows()) {
    throw UsageError(fmt::format("the query scale has {} values but the queries have {} dimensions",
                                 scale_.size(), queries.rows()));
  }
  for (Eigen::Index d = 0; d < scale_.size(); ++d) {
    if (!(scale_(d) > 0.0) || !std::isfinite(scale_(d))) {
      throw UsageError(
          fmt::format("query scale {} of dimension {} must be finite and > 0", scale_(d), d));
    }
  }
  if (!queries.allFinite()) throw DataError("", "a demo's query is not finite");
  points_ = scale_.cwiseInverse().asDiagonal() * queries;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(points_.cols()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  nodes_.reserve(order.size());
  root_ = build(order, 0, order.size(), 0);
}

int QueryIndex::build(std::vector<Eigen::Index>& order, std::size_t begin, std::size_t end,
                      int depth) {
  if (begin >= end) return -1;
  const int axis = dim() ? depth % static_cast<int>(dim()) : 0;
  const std::size_t mid = begin + (end - begin) / 2;
  const auto first = order.begin() + static_cast<std::ptrdiff_t>(begin);
  std::nth_element(
      first, order.begin() + static_cast<std::ptrdiff_t>(mid),
      order.begin() + static_cast<std::ptrdiff_t>(end),
      [&](Eigen::Index a, Eigen::Index b) { return points_(axis, a) < points_(axis, b); });
  const int node = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{order[mid], axis, -1, -1});
  const int left = build(order, begin, mid, depth + 1);
  const int right = build(order, mid + 1, end, depth + 1);
  nodes_[static_cast<std::size_t>(node)].left = left;
  nodes_[static_cast<std::size_t>(node)].right = right;
  return node;
}

void QueryIndex::search(int node, const Eigen::VectorXd& p, double radius2,
                        std::vector<Neighbour>& out) const {
  while (node >= 0) {
    const Node& n = nodes_[static_cast<std::size_t>(node)];
    const double d2 = (points_.col(n.point) - p).squaredNorm();
    if (d2 < radius2) out.push_back(Neighbour{n.point, std::sqrt(d2), 0.0});
    const double delta = p(n.axis) - points_(n.axis, n.point);
    const int near = delta < 0.0 ? n.left : n.right;
    const int far = delta < 0.0 ? n.right : n.left;
    if (delta * delta < radius2) search(far, p, radius2, out);
    node = near;
  }
}

void QueryIndex::nearest(int node, const Eigen::VectorXd& p, Eigen::Index exclude,
                         Eigen::Index& best, double& best2) const {
  if (node < 0) return;
  const Node& n = nodes_[static_cast<std::size_t>(node)];
  const double d2 = (points_.col(n.point) - p).squaredNorm();
  if (n.point != exclude && d2 < best2) {
    best2 = d2;
    best = n.point;
  }
  const double delta = p(n.axis) - points_(n.axis, n.point);
  nearest(delta < 0.0 ? n.left : n.right, p, exclude, best, best2);
  if (delta * delta < best2) nearest(delta < 0.0 ? n.right : n.left, p, exclude, best, best2);
}

std::vector<Neighbour> QueryIndex::within(const Eigen::VectorXd& query, double radius) const {
  if (query.size() != dim()) {
    throw UsageError(
        fmt::format("the query ({}) has {} dimension{} but the database's queries have {}",
                    format_vector(query), query.size(), query.size() == 1 ? "" : "s", dim()));
  }
  if (!query.allFinite()) throw UsageError("the query is not finite");
  std::vector<Neighbour> out;
  search(root_, scale_.cwiseInverse().cwiseProduct(query), radius * radius, out);
  std::sort(out.begin(), out.end(),
            [](const Neighbour& a, const Neighbour& b) { return a.index < b.index; });
  return out;
}

std::vector<Neighbour> QueryIndex::kernel_weights(const Eigen::VectorXd& query, double h,
                                                  Eigen::Index exclude) const {
  if (!(h > 0.0) || !std::isfinite(h)) {
    throw UsageError(fmt::format("the bandwidth must be finite and > 0, got {}", h));
  }
  std::vector<Neighbour> out;
  for (Neighbour& n : within(query, h)) {
    if (n.index == exclude) continue;
    n.weight = tricube(n.distance / h);  // Eq. 17
    if (n.weight > 0.0) out.push_back(n);
  }
  return out;
}

double QueryIndex::median_spacing() const {
  if (size() < 2) return 0.0;
  std::vector<double> spacing;
  spacing.reserve(static_cast<std::size_t>(size()));
  for (Eigen::Index i = 0; i < size(); ++i) {
    Eigen::Index best = -1;
    double best2 = std::numeric_limits<double>::infinity();
    nearest(root_, points_.col(i), i, best, best2);
    spacing.push_back(std::sqrt(best2));
  }
  const auto mid = spacing.begin() + static_cast<std::ptrdiff_t>(spacing.size() / 2);
  std::nth_element(spacing.begin(), mid, spacing.end());
  return *mid;
}

Quat normalized_component_mean(const std::vector<Quat>& qs, const Eigen::VectorXd& cs) {
  if (qs.empty() || static_cast<Eigen::Index>(qs.size()) != cs.size()) {
    throw UsageError("normalized_component_mean: orientations and coefficients must match");
  }
  Eigen::Index ref = 0;
  cs.cwiseAbs().maxCoeff(&ref);
  const Quat& reference = qs[static_cast<std::size_t>(ref)];
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const double sign = qdot(qs[i], reference) < 0.0 ? -1.0 : 1.0;  // q ~ -q
    sum += cs(static_cast<Eigen::Index>(i)) * sign * to_wxyz(qs[i]);
  }
  const double norm = sum.norm();
  if (!(norm > 0.0)) throw NumericalError("the weighted sum of quaternions is zero");
  return quat_from_wxyz(sum / norm);  // Eq. 31
}

Quat sphere_mean(const std::vector<Quat>& qs, const Eigen::VectorXd& cs, const MeanOptions& options,
                 const std::string& what, const std::vector<std::string>& names) {
  if (qs.empty() || static_cast<Eigen::Index>(qs.size()) != cs.size() ||
      names.size() != qs.size()) {
    throw UsageError("sphere_mean: orientations, coefficients and names must match");
  }
  Eigen::Index ref = 0;
  cs.cwiseAbs().maxCoeff(&ref);
  const Quat reference = qs[static_cast<std::size_t>(ref)];
  std::vector<Quat> aligned(qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) {
    aligned[i] = qdot(qs[i], reference) < 0.0 ? Quat(-qs[i].coeffs()) : qs[i];  // q ~ -q
    const double angle = distance(reference, aligned[i]);                       // Eq. 9
    if (angle > options.max_spread) {
      throw DataError("",
                      fmt::format("demos {} and {} have {}s {:.3g} rad apart (more than {:.3g}): "
                                  "their weighted mean on S^3 is not well defined; use a "
                                  "smaller --bandwidth or check that the demos belong together",
                                  names[static_cast<std::size_t>(ref)], names[i], what, angle,
                                  options.max_spread));
    }
  }
  if (options.kind == SphereMean::median && cs.minCoeff() < 0.0) {
    throw UsageError(
        "the weighted median on S^3 needs non-negative weights (locally constant model)");
  }
  Quat q = normalized_component_mean(aligned, cs);  // Eq. 31, the initial guess
  const auto n = static_cast<Eigen::Index>(aligned.size());
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    if (options.kind == SphereMean::karcher) {
      // Gradient step of sum_i c_i d(q, q_i)^2 (Eq. 9 squared): the weighted tangent mean.
      for (Eigen::Index i = 0; i < n; ++i) {
        step += cs(i) * log_difference(aligned[static_cast<std::size_t>(i)], q);
      }
      step /= cs.sum();
    } else {
      // Weiszfeld's iteration for the literal Eq. 30: weights c_i / d_i; at a demo's
      // orientation, stay there if it is the median (the others' pull is at most its weight).
      Eigen::Vector3d pull = Eigen::Vector3d::Zero();
      double total = 0.0, at_point = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d u = log_difference(aligned[static_cast<std::size_t>(i)], q);
        const double d = u.norm();
        if (d < kCoincide) {
          at_point += cs(i);
          continue;
        }
        pull += (cs(i) / d) * u;
        total += cs(i) / d;
      }
      if (total > 0.0) {
        const double strength = pull.norm();
        const double shrink = strength > 0.0 ? std::max(0.0, 1.0 - at_point / strength) : 0.0;
        step = shrink * pull / total;
      }
    }
    q = qexp(step) * q;
    q.normalize();
    if (step.norm() <= options.tolerance) {
      return qdot(q, reference) < 0.0 ? Quat(-q.coeffs()) : q;
    }
  }
  throw NumericalError(
      fmt::format("the weighted mean of the {}s did not converge to {:g} rad in {} "
                  "iterations",
                  what, options.tolerance, options.max_iterations));
}

}  // namespace cdmp::lwr
