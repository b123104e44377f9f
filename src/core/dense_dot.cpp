// Float32-by-float64 dot products and axpy, runtime-dispatched AVX2/FMA (see dense_dot.h).
#include "kdes/core/dense_dot.h"

#include "simd.h"

namespace kdes::core {
namespace {

double dotGeneric(const float* x, const double* w, std::size_t n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += static_cast<double>(x[k]) * w[k];
    s1 += static_cast<double>(x[k + 1]) * w[k + 1];
    s2 += static_cast<double>(x[k + 2]) * w[k + 2];
    s3 += static_cast<double>(x[k + 3]) * w[k + 3];
  }
  for (; k < n; ++k) s0 += static_cast<double>(x[k]) * w[k];
  return (s0 + s1) + (s2 + s3);
}

void axpyGeneric(double a, const float* x, double* w, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) w[k] += a * static_cast<double>(x[k]);
}

double sqnormGeneric(const float* x, std::size_t n) {
  double s0 = 0, s1 = 0;
  std::size_t k = 0;
  for (; k + 2 <= n; k += 2) {
    s0 += static_cast<double>(x[k]) * x[k];
    s1 += static_cast<double>(x[k + 1]) * x[k + 1];
  }
  for (; k < n; ++k) s0 += static_cast<double>(x[k]) * x[k];
  return s0 + s1;
}

#ifdef KDES_SIMD_X86
KDES_TARGET_AVX2_FMA inline double hsum(__m256d v) {
  const __m128d lo = _mm256_castpd256_pd128(v), hi = _mm256_extractf128_pd(v, 1);
  const __m128d s = _mm_add_pd(lo, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

KDES_TARGET_AVX2_FMA double dotAvx2(const float* x, const double* w, std::size_t n) {
  __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd(), a3 = _mm256_setzero_pd();
  std::size_t k = 0;
  for (; k + 16 <= n; k += 16) {
    const __m256 f0 = _mm256_loadu_ps(x + k), f1 = _mm256_loadu_ps(x + k + 8);
    a0 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(f0)), _mm256_loadu_pd(w + k), a0);
    a1 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(f0, 1)), _mm256_loadu_pd(w + k + 4), a1);
    a2 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(f1)), _mm256_loadu_pd(w + k + 8), a2);
    a3 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(f1, 1)), _mm256_loadu_pd(w + k + 12), a3);
  }
  for (; k + 4 <= n; k += 4) a0 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(x + k)), _mm256_loadu_pd(w + k), a0);
  double s = hsum(_mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3)));
  for (; k < n; ++k) s += static_cast<double>(x[k]) * w[k];
  return s;
}

KDES_TARGET_AVX2_FMA void axpyAvx2(double a, const float* x, double* w, std::size_t n) {
  const __m256d av = _mm256_set1_pd(a);
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256 f = _mm256_loadu_ps(x + k);
    _mm256_storeu_pd(w + k, _mm256_fmadd_pd(av, _mm256_cvtps_pd(_mm256_castps256_ps128(f)), _mm256_loadu_pd(w + k)));
    _mm256_storeu_pd(w + k + 4,
                     _mm256_fmadd_pd(av, _mm256_cvtps_pd(_mm256_extractf128_ps(f, 1)), _mm256_loadu_pd(w + k + 4)));
  }
  for (; k < n; ++k) w[k] += a * static_cast<double>(x[k]);
}

KDES_TARGET_AVX2_FMA double sqnormAvx2(const float* x, std::size_t n) {
  __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd();
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256 f = _mm256_loadu_ps(x + k);
    const __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(f)), hi = _mm256_cvtps_pd(_mm256_extractf128_ps(f, 1));
    a0 = _mm256_fmadd_pd(lo, lo, a0);
    a1 = _mm256_fmadd_pd(hi, hi, a1);
  }
  double s = hsum(_mm256_add_pd(a0, a1));
  for (; k < n; ++k) s += static_cast<double>(x[k]) * x[k];
  return s;
}

#endif

}  // namespace

bool denseDotUsesAvx2() { return simd::haveAvx2Fma(); }

double dotFloatDouble(const float* x, const double* w, std::size_t n) {
#ifdef KDES_SIMD_X86
  if (denseDotUsesAvx2()) return dotAvx2(x, w, n);
#endif
  return dotGeneric(x, w, n);
}

void axpyFloatDouble(double a, const float* x, double* w, std::size_t n) {
#ifdef KDES_SIMD_X86
  if (denseDotUsesAvx2()) return axpyAvx2(a, x, w, n);
#endif
  axpyGeneric(a, x, w, n);
}

double squaredNormFloat(const float* x, std::size_t n) {
#ifdef KDES_SIMD_X86
  if (denseDotUsesAvx2()) return sqnormAvx2(x, n);
#endif
  return sqnormGeneric(x, n);
}

}  // namespace kdes::core
