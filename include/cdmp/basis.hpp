// The Gaussian basis of a DMP's forcing terms (Kramberger et al. 2016, Eqs. 4, 5 and the
// regression matrix of Eq. 25), with the evaluation of only the kernels near the phase that the
// rollout (cdmp/rollout.hpp), the fit (cdmp/fit.hpp) and the generalization use.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace cdmp {

namespace detail {
struct KernelWindows;  // where the kernels near a phase are (private to the library)
}  // namespace detail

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
  /// kLogKernelCutoff below the largest one left out (psi_i < 1e-12 max psi, as the fit does):
  /// each row differs from regressors() by less than N * 1e-12 relative. Writes out(i) for the
  /// returned range only (zeros for the left-out kernels inside it) and leaves the rest of `out`
  /// untouched, so f(x) = out.segment(first, count) . w.middleRows(first, count). For a basis with
  /// strictly decreasing centers (every Eq. 5 basis) only the kernels near x are looked at;
  /// otherwise every kernel. `out` must have size N; no allocation.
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
  Eigen::VectorXd centers_;
  Eigen::VectorXd widths_;
  // Computed with the centers and widths, never changed after: copies share it.
  std::shared_ptr<const detail::KernelWindows> windows_;
};

}  // namespace cdmp
