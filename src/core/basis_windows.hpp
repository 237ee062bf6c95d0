// Internal to the library: where the kernels of Eq. 5 that can be active near a phase are, so
// that Basis (cdmp/basis.hpp) evaluates about ten of them per phase instead of all N. Computed
// once with the basis; the same kernels come out active as over all N, the others 0 (the unit
// tests compare against an evaluation of every kernel).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cdmp/basis.hpp"

namespace cdmp::detail {

struct KernelWindows {
  KernelWindows(const Eigen::VectorXd& centers, const Eigen::VectorXd& widths);

  /// k, the first center <= x (N when none is), by bisection; 0 unless `decreasing` and x is
  /// finite (then every kernel is used).
  Eigen::Index locate(const Eigen::VectorXd& centers, double x) const;
  /// locate() by walking from `hint`: a step or two for phases that move slowly.
  Eigen::Index walk(const Eigen::VectorXd& centers, double x, Eigen::Index hint) const;
  /// The kernels [first, first + count) that can be within the cutoff of the largest for a phase
  /// x with c_{k-1} > x >= c_k: every kernel unless the centers are decreasing and x is finite.
  Basis::KernelRange around(const Eigen::VectorXd& centers, const Eigen::VectorXd& widths, double x,
                            Eigen::Index k) const;

  bool decreasing = false;    // centers strictly decreasing: x can be located by bisection
  Eigen::VectorXd min_below;  // (N) min_{j <= i} h_j: bounds the exponents of kernels 0..i
  Eigen::VectorXd min_above;  // (N) min_{j >= i} h_j: bounds the exponents of kernels i..N-1
  // windows[k] for 1 <= k <= N-1: the kernels that can be within the cutoff for a phase with
  // c_{k-1} > x >= c_k (empty when not computed: then around() searches outwards).
  std::vector<Basis::KernelRange> windows;
};

}  // namespace cdmp::detail
