#include "correlate.hpp"

#include <cmath>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CDMP_CORRELATE_AVX2 1
#include <immintrin.h>
#endif

namespace cdmp::detail {

void correlate_scalar(const double* w, Eigen::Index taps, const double* x, Eigen::Index n,
                      double* out) {
  for (Eigen::Index j = 0; j < n; ++j) {
    double sum = 0.0;
    for (Eigen::Index k = 0; k < taps; ++k) sum += w[k] * x[j + k];
    out[j] = sum;
  }
}

#ifdef CDMP_CORRELATE_AVX2

namespace {

// Thirty-two outputs out[0..31] in eight accumulators of four lanes (written out, so that they
// stay in registers; eight chains of fused multiply-adds keep both FMA units busy through their
// latency): each tap is one broadcast of w[k] and eight unaligned loads of x.
__attribute__((target("avx2,fma"))) inline void correlate32(const double* w, Eigen::Index taps,
                                                            const double* x, double* out) {
  __m256d s0 = _mm256_setzero_pd();
  __m256d s1 = _mm256_setzero_pd();
  __m256d s2 = _mm256_setzero_pd();
  __m256d s3 = _mm256_setzero_pd();
  __m256d s4 = _mm256_setzero_pd();
  __m256d s5 = _mm256_setzero_pd();
  __m256d s6 = _mm256_setzero_pd();
  __m256d s7 = _mm256_setzero_pd();
  for (Eigen::Index k = 0; k < taps; ++k) {
    const __m256d wk = _mm256_broadcast_sd(w + k);
    const double* xk = x + k;
    s0 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk), s0);
    s1 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk + 4), s1);
    s2 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk + 8), s2);
    s3 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk + 12), s3);
    s4 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk + 16), s4);
    s5 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk + 20), s5);
    s6 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk + 24), s6);
    s7 = _mm256_fmadd_pd(wk, _mm256_loadu_pd(xk + 28), s7);
  }
  _mm256_storeu_pd(out, s0);
  _mm256_storeu_pd(out + 4, s1);
  _mm256_storeu_pd(out + 8, s2);
  _mm256_storeu_pd(out + 12, s3);
  _mm256_storeu_pd(out + 16, s4);
  _mm256_storeu_pd(out + 20, s5);
  _mm256_storeu_pd(out + 24, s6);
  _mm256_storeu_pd(out + 28, s7);
}

// Four outputs out[0..3] in one accumulator.
__attribute__((target("avx2,fma"))) inline void correlate4(const double* w, Eigen::Index taps,
                                                           const double* x, double* out) {
  __m256d s0 = _mm256_setzero_pd();
  for (Eigen::Index k = 0; k < taps; ++k) {
    s0 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + k), _mm256_loadu_pd(x + k), s0);
  }
  _mm256_storeu_pd(out, s0);
}

__attribute__((target("avx2,fma"))) void correlate_avx2(const double* w, Eigen::Index taps,
                                                        const double* x, Eigen::Index n,
                                                        double* out) {
  Eigen::Index j = 0;
  for (; j + 32 <= n; j += 32) correlate32(w, taps, x + j, out + j);
  for (; j + 4 <= n; j += 4) correlate4(w, taps, x + j, out + j);
  for (; j < n; ++j) {  // the last 1-3 outputs, in the same order with the same fused steps
    double sum = 0.0;
    for (Eigen::Index k = 0; k < taps; ++k) sum = std::fma(w[k], x[j + k], sum);
    out[j] = sum;
  }
}

}  // namespace

bool correlate_vectorized() {
  static const bool supported = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return supported;
}

void correlate(const double* w, Eigen::Index taps, const double* x, Eigen::Index n, double* out) {
  if (correlate_vectorized()) {
    correlate_avx2(w, taps, x, n, out);
  } else {
    correlate_scalar(w, taps, x, n, out);
  }
}

#else

bool correlate_vectorized() { return false; }

void correlate(const double* w, Eigen::Index taps, const double* x, Eigen::Index n, double* out) {
  correlate_scalar(w, taps, x, n, out);
}

#endif

}  // namespace cdmp::detail
