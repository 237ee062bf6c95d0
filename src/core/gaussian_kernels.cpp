#include "gaussian_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CDMP_GAUSSIAN_KERNELS_AVX2 1
#include <immintrin.h>
#endif

namespace cdmp::detail {

double gaussian_kernels_scalar(const double* centers, const double* widths, double x,
                               Eigen::Index count, double cutoff, double* psi) {
  double top = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < count; ++i) {
    const double d = x - centers[i];
    psi[i] = -widths[i] * d * d;  // Eq. 5: -h_i (x - c_i)^2
    top = std::max(top, psi[i]);
  }
  double sum = 0.0;
  for (Eigen::Index i = 0; i < count; ++i) {
    const double e = psi[i] - top;
    psi[i] = e > cutoff ? std::exp(e) : 0.0;
    sum += psi[i];
  }
  return sum;
}

#ifdef CDMP_GAUSSIAN_KERNELS_AVX2

namespace {

// 1/k!, k = 0..13: the Taylor series of exp on |r| <= ln(2)/2, whose first term left out,
// (ln 2 / 2)^14 / 14! * exp(ln 2 / 2) < 6e-18, is far below the rounding of the result.
constexpr double inverse_factorial(int k) { return k == 0 ? 1.0 : inverse_factorial(k - 1) / k; }

// exp(e) lane by lane for e in [-700, 0]: e = n ln 2 + r with n = round(e / ln 2) and
// |r| <= ln(2)/2 (Cody and Waite: ln 2 in two parts, so r keeps its low bits), exp(r) by the
// series above (Estrin's scheme: a shorter chain of dependent operations than Horner's), and 2^n
// written straight into the exponent bits.
__attribute__((target("avx2,fma"))) inline __m256d exp_lanes(__m256d e) {
  const __m256d round_shift = _mm256_set1_pd(0x1.8p52);  // adding it rounds to an integer
  const __m256d t = _mm256_fmadd_pd(e, _mm256_set1_pd(0x1.71547652b82fep0), round_shift);
  const __m256d n = _mm256_sub_pd(t, round_shift);                           // round(e / ln 2)
  __m256d r = _mm256_fnmadd_pd(n, _mm256_set1_pd(0x1.62e42fefa39efp-1), e);  // e - n ln2_hi
  r = _mm256_fnmadd_pd(n, _mm256_set1_pd(0x1.abc9e3b39803fp-56), r);         // - n ln2_lo
  // exp(r) = 1 + r q(r), q(r) = sum_k r^k / (k + 1)!, k = 0..12: the error of q is scaled by
  // |r q| / exp(r) < 0.42 in the result, whose last step is a single rounding.
  const auto c = [](int k) { return inverse_factorial(k + 1); };
  const __m256d r2 = _mm256_mul_pd(r, r);
  const __m256d r4 = _mm256_mul_pd(r2, r2);
  const __m256d r8 = _mm256_mul_pd(r4, r4);
  const __m256d q01 = _mm256_fmadd_pd(_mm256_set1_pd(c(1)), r, _mm256_set1_pd(c(0)));
  const __m256d q23 = _mm256_fmadd_pd(_mm256_set1_pd(c(3)), r, _mm256_set1_pd(c(2)));
  const __m256d q45 = _mm256_fmadd_pd(_mm256_set1_pd(c(5)), r, _mm256_set1_pd(c(4)));
  const __m256d q67 = _mm256_fmadd_pd(_mm256_set1_pd(c(7)), r, _mm256_set1_pd(c(6)));
  const __m256d q89 = _mm256_fmadd_pd(_mm256_set1_pd(c(9)), r, _mm256_set1_pd(c(8)));
  const __m256d q1011 = _mm256_fmadd_pd(_mm256_set1_pd(c(11)), r, _mm256_set1_pd(c(10)));
  const __m256d q03 = _mm256_fmadd_pd(q23, r2, q01);
  const __m256d q47 = _mm256_fmadd_pd(q67, r2, q45);
  const __m256d q811 = _mm256_fmadd_pd(q1011, r2, q89);
  const __m256d q07 = _mm256_fmadd_pd(q47, r4, q03);
  const __m256d q812 = _mm256_fmadd_pd(_mm256_set1_pd(c(12)), r4, q811);
  const __m256d q = _mm256_fmadd_pd(q812, r8, q07);
  const __m256d series = _mm256_fmadd_pd(r, q, _mm256_set1_pd(1.0));
  // t holds n + 1.5 2^52, so its low mantissa bits are n in two's complement: (n + 1023) << 52
  // is the double 2^n (n >= -1022 for e >= -700).
  const __m256i bits =
      _mm256_slli_epi64(_mm256_add_epi64(_mm256_castpd_si256(t), _mm256_set1_epi64x(1023)), 52);
  return _mm256_mul_pd(series, _mm256_castsi256_pd(bits));
}

// The exponents of Eq. 5 of four kernels, -h_i (x - c_i)^2, rounded as the scalar code does.
__attribute__((target("avx2,fma"))) inline __m256d exponent_lanes(__m256d x, __m256d centers,
                                                                  __m256d widths) {
  const __m256d d = _mm256_sub_pd(x, centers);
  return _mm256_mul_pd(_mm256_mul_pd(_mm256_sub_pd(_mm256_setzero_pd(), widths), d), d);
}

// psi = exp_lanes(e - top) where e - top > floor, 0 elsewhere (and for NaN); added to `sums`.
__attribute__((target("avx2,fma"))) inline __m256d kernel_lanes(__m256d e, __m256d top,
                                                                __m256d floor, __m256d& sums) {
  const __m256d relative = _mm256_sub_pd(e, top);
  const __m256d keep = _mm256_cmp_pd(relative, floor, _CMP_GT_OQ);
  // max_pd returns its second operand for NaN, so exp_lanes sees only numbers in range.
  const __m256d clamped = _mm256_min_pd(_mm256_max_pd(relative, floor), _mm256_setzero_pd());
  const __m256d psi = _mm256_and_pd(exp_lanes(clamped), keep);
  sums = _mm256_add_pd(sums, psi);
  return psi;
}

__attribute__((target("avx2,fma"))) double gaussian_kernels_avx2(const double* centers,
                                                                 const double* widths, double x,
                                                                 Eigen::Index count, double cutoff,
                                                                 double* psi) {
  const __m256d x4 = _mm256_set1_pd(x);
  const Eigen::Index whole = count - count % 4;
  // The last 1-3 kernels through a lane mask: nothing past [0, count) is read or written; their
  // masked lanes get the exponent -inf, which neither wins the max nor passes the cutoff.
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256i mask = _mm256_cmpgt_epi64(_mm256_set1_epi64x(count - whole), lane);
  const __m256d minus_inf = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
  // Pass 1: the exponents and their largest (max_pd keeps its second operand for NaN, so a NaN
  // exponent never becomes the top, as std::max in the scalar code).
  __m256d tops = minus_inf;
  for (Eigen::Index i = 0; i < whole; i += 4) {
    const __m256d e = exponent_lanes(x4, _mm256_loadu_pd(centers + i), _mm256_loadu_pd(widths + i));
    _mm256_storeu_pd(psi + i, e);
    tops = _mm256_max_pd(e, tops);
  }
  __m256d tail = minus_inf;
  if (whole < count) {
    const __m256d e = exponent_lanes(x4, _mm256_maskload_pd(centers + whole, mask),
                                     _mm256_maskload_pd(widths + whole, mask));
    tail = _mm256_blendv_pd(minus_inf, e, _mm256_castsi256_pd(mask));
    tops = _mm256_max_pd(tail, tops);
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, tops);
  const double top = std::max(std::max(lanes[0], lanes[1]), std::max(lanes[2], lanes[3]));
  // Pass 2: the kernels relative to the top.
  const __m256d top4 = _mm256_set1_pd(top);
  const __m256d floor = _mm256_set1_pd(cutoff);
  __m256d sums = _mm256_setzero_pd();
  for (Eigen::Index i = 0; i < whole; i += 4) {
    _mm256_storeu_pd(psi + i, kernel_lanes(_mm256_loadu_pd(psi + i), top4, floor, sums));
  }
  if (whole < count) {
    _mm256_maskstore_pd(psi + whole, mask, kernel_lanes(tail, top4, floor, sums));
  }
  _mm256_store_pd(lanes, sums);
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
}

}  // namespace

bool gaussian_kernels_vectorized() {
  static const bool supported = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return supported;
}

double gaussian_kernels(const double* centers, const double* widths, double x, Eigen::Index count,
                        double cutoff, double* psi) {
  if (gaussian_kernels_vectorized()) {
    return gaussian_kernels_avx2(centers, widths, x, count, cutoff, psi);
  }
  return gaussian_kernels_scalar(centers, widths, x, count, cutoff, psi);
}

#else

bool gaussian_kernels_vectorized() { return false; }

double gaussian_kernels(const double* centers, const double* widths, double x, Eigen::Index count,
                        double cutoff, double* psi) {
  return gaussian_kernels_scalar(centers, widths, x, count, cutoff, psi);
}

#endif

}  // namespace cdmp::detail
