// Internal to the project: the sliding weighted sums of the smoothing's interior samples (one
// shared row over many windows), the larger part of a smoothing pass (smoothing.cpp).
#pragma once

#include <Eigen/Core>

namespace cdmp::detail {

/// out[j] = sum_{k < taps} w[k] x[j + k] for j = 0..n-1 (x holds n + taps - 1 values), each sum
/// taken in the order k = 0, 1, ... On a CPU with AVX2 and FMA thirty-two outputs at a time (fused
/// multiply-adds: each sum rounds differently from the scalar one, within taps 2^-53 sum |w x|);
/// elsewhere correlate_scalar.
void correlate(const double* w, Eigen::Index taps, const double* x, Eigen::Index n, double* out);

/// True when correlate takes the AVX2 + FMA path on this CPU.
bool correlate_vectorized();

/// correlate without the AVX2 path, output by output (the tests' reference).
void correlate_scalar(const double* w, Eigen::Index taps, const double* x, Eigen::Index n,
                      double* out);

}  // namespace cdmp::detail
