// Internal to the project: the Gaussian kernels of Eq. 5 (Kramberger et al. 2016) over a range of
// centers, the larger part of the cost of a DMP step and of a fit (about ten kernels per phase for
// N = 50, one exp each).
#pragma once

#include <Eigen/Core>

namespace cdmp::detail {

/// The kernels [0, count) of Eq. 5 at the phase x, relative to the largest one:
/// psi[i] = exp(e_i - top) with e_i = -widths[i] (x - centers[i])^2 and top = max_i e_i where
/// e_i - top > cutoff, 0 where not (or where e_i is NaN); returns the sum of the psi[i] (>= 1 for
/// a finite x: the largest kernel is exp(0)). On a CPU with AVX2 and FMA four kernels at a time,
/// exp by the polynomial of exp_lanes (within 1.5 2^-52 relative of std::exp: the unit test
/// measures 1.0); elsewhere kernel by kernel with std::exp (gaussian_kernels_scalar). `cutoff`
/// must be in [-700, 0).
double gaussian_kernels(const double* centers, const double* widths, double x, Eigen::Index count,
                        double cutoff, double* psi);

/// True when gaussian_kernels takes the AVX2 + FMA path on this CPU.
bool gaussian_kernels_vectorized();

/// gaussian_kernels without the AVX2 path: std::exp kernel by kernel (the tests' reference), for
/// any cutoff < 0.
double gaussian_kernels_scalar(const double* centers, const double* widths, double x,
                               Eigen::Index count, double cutoff, double* psi);

}  // namespace cdmp::detail
