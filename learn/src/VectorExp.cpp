#include "VectorExp.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>

namespace latnav::learn::detail {

namespace {

constexpr double kLo = -708.0, kHi = 709.0;

__attribute__((target("avx2,fma"))) void expAvx2(const double* x, double* out, std::size_t n) {
  const __m256d lo = _mm256_set1_pd(kLo), hi = _mm256_set1_pd(kHi);
  const __m256d log2e = _mm256_set1_pd(1.4426950408889634074);
  const __m256d ln2hi = _mm256_set1_pd(6.93145751953125e-1), ln2lo = _mm256_set1_pd(1.42860682030941723212e-6);
  const __m256d magic = _mm256_set1_pd(6755399441055744.0);  // 1.5 * 2^52: rounds to an integer in the low bits
  const __m256i bias = _mm256_set1_epi64x(1023);
  // 1/k! for k = 11 .. 0 (Horner).
  const double c[12] = {1.0 / 39916800.0, 1.0 / 3628800.0, 1.0 / 362880.0, 1.0 / 40320.0, 1.0 / 5040.0, 1.0 / 720.0,
                        1.0 / 120.0,      1.0 / 24.0,      1.0 / 6.0,      0.5,            1.0,          1.0};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    __m256d v = _mm256_min_pd(_mm256_max_pd(_mm256_loadu_pd(x + i), lo), hi);
    const __m256d k = _mm256_round_pd(_mm256_mul_pd(v, log2e), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    __m256d r = _mm256_fnmadd_pd(k, ln2hi, v);
    r = _mm256_fnmadd_pd(k, ln2lo, r);
    __m256d p = _mm256_set1_pd(c[0]);
    for (int j = 1; j < 12; ++j) p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(c[j]));
    const __m256i ki = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(k, magic)), _mm256_castpd_si256(magic));
    const __m256d scale = _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(ki, bias), 52));
    _mm256_storeu_pd(out + i, _mm256_mul_pd(p, scale));
  }
  for (; i < n; ++i) out[i] = std::exp(std::clamp(x[i], kLo, kHi));
}

}  // namespace

void expArrayScalar(const double* x, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = std::exp(std::clamp(x[i], kLo, kHi));
}

bool expArrayVectorised() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}

void expArray(const double* x, double* out, std::size_t n) {
  if (expArrayVectorised())
    expAvx2(x, out, n);
  else
    expArrayScalar(x, out, n);
}

}  // namespace latnav::learn::detail
