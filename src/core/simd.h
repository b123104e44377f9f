#pragma once
// Internal to the library (not installed): run-time SIMD dispatch and the fast float
// exponentials of the core and pooling kernels, in one place.
//
// Dispatch: no file is compiled with -m / -march flags (PCL headers must never see them,
// and one binary must run on any x86-64). AVX2 code sits in functions marked
// KDES_TARGET_AVX2 / KDES_TARGET_AVX2_FMA (GCC/Clang target attributes), called only when
// haveAvx2() / haveAvx2Fma() say the CPU has the instructions (checked once per process);
// loops that need no intrinsics are KDES_CLONES_AVX2 (one AVX2 clone and a default clone,
// chosen by the loader). Every AVX2 path is written to give the same bits as its scalar
// twin, or says where it does not. This header includes no PCL header.
//
// Fast exponentials, both exp(x) = 2^n exp(r) with x = n ln2 + r, |r| <= ln2 / 2, 2^n
// built in the exponent bits:
//   expNonPositive / expNonPositive8: degree-6 Taylor polynomial of exp(r), ln2 split
//     0.693145751953125 + 1.428606765330187045e-06, n rounded by the 1.5 * 2^23 trick,
//     inputs below -87 clamped there (relative error < 2e-7). Plain multiplies and adds in
//     one fixed order (no FMA), so the scalar and the 8-wide forms give identical values.
//   expCephes8: the Cephes expf polynomial with FMA, ln2 split 0.693359375 -
//     2.12194440e-4, inputs below -87.3 clamped there (so no denormal results); relative
//     error 1.2e-7 on [-87.3, 0]. Not bit-equal to expNonPositive.
#include <cstdint>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define KDES_SIMD_X86 1
#define KDES_TARGET_AVX2 __attribute__((target("avx2")))
#define KDES_TARGET_AVX2_FMA __attribute__((target("avx2,fma")))
#define KDES_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define KDES_CLONES_AVX2
#endif

namespace kdes::simd {

/// True when the CPU has AVX2 (checked once).
inline bool haveAvx2() {
#ifdef KDES_SIMD_X86
  static const bool ok = __builtin_cpu_supports("avx2");
  return ok;
#else
  return false;
#endif
}

/// True when the CPU has AVX2 and FMA (checked once).
inline bool haveAvx2Fma() {
#ifdef KDES_SIMD_X86
  static const bool ok = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return ok;
#else
  return false;
#endif
}

/// exp(x) for x <= 0 in float, branch-free so loops over it vectorise (see the header).
inline float expNonPositive(float x) {
  x = x < -87.f ? -87.f : x;
  // Round to nearest with the 1.5 * 2^23 trick (vectorises without SSE4.1).
  const float kf = (x * 1.44269504088896341f + 12582912.f) - 12582912.f;
  const float r = x - kf * 0.693145751953125f - kf * 1.428606765330187045e-06f;
  float p = 1.f / 720.f;
  p = p * r + 1.f / 120.f;
  p = p * r + 1.f / 24.f;
  p = p * r + 1.f / 6.f;
  p = p * r + 0.5f;
  p = p * r + 1.f;
  p = p * r + 1.f;
  const int ki = static_cast<int>(kf);
  std::uint32_t bits = static_cast<std::uint32_t>(ki + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

#ifdef KDES_SIMD_X86
/// expNonPositive on 8 lanes: the same float operations in the same order (no FMA), so
/// the same values; x < -87 becomes -87 (x itself when NaN, as the scalar code).
KDES_TARGET_AVX2 inline __m256 expNonPositive8(__m256 x) {
  x = _mm256_max_ps(_mm256_set1_ps(-87.f), x);
  const __m256 magic = _mm256_set1_ps(12582912.f);
  const __m256 kf = _mm256_sub_ps(_mm256_add_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)), magic), magic);
  const __m256 r = _mm256_sub_ps(_mm256_sub_ps(x, _mm256_mul_ps(kf, _mm256_set1_ps(0.693145751953125f))),
                                 _mm256_mul_ps(kf, _mm256_set1_ps(1.428606765330187045e-06f)));
  const __m256 one = _mm256_set1_ps(1.f);
  __m256 q = _mm256_set1_ps(1.f / 720.f);
  q = _mm256_add_ps(_mm256_mul_ps(q, r), _mm256_set1_ps(1.f / 120.f));
  q = _mm256_add_ps(_mm256_mul_ps(q, r), _mm256_set1_ps(1.f / 24.f));
  q = _mm256_add_ps(_mm256_mul_ps(q, r), _mm256_set1_ps(1.f / 6.f));
  q = _mm256_add_ps(_mm256_mul_ps(q, r), _mm256_set1_ps(0.5f));
  q = _mm256_add_ps(_mm256_mul_ps(q, r), one);
  q = _mm256_add_ps(_mm256_mul_ps(q, r), one);
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvttps_epi32(kf), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(q, _mm256_castsi256_ps(e));
}

/// Cephes expf on 8 lanes with FMA (see the header); for x <= 0.
KDES_TARGET_AVX2_FMA inline __m256 expCephes8(__m256 x) {
  const __m256 lo = _mm256_set1_ps(-87.3f);
  x = _mm256_max_ps(x, lo);
  const __m256 log2e = _mm256_set1_ps(1.44269504088896341f);
  const __m256 ln2_hi = _mm256_set1_ps(0.693359375f), ln2_lo = _mm256_set1_ps(-2.12194440e-4f);
  const __m256 fn = _mm256_round_ps(_mm256_mul_ps(x, log2e), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256 r = _mm256_fnmadd_ps(fn, ln2_hi, x);
  r = _mm256_fnmadd_ps(fn, ln2_lo, r);
  __m256 p = _mm256_set1_ps(1.9875691500e-4f);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.3981999507e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(8.3334519073e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(4.1665795894e-2f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.6666665459e-1f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(5.0000001201e-1f));
  const __m256 r2 = _mm256_mul_ps(r, r);
  p = _mm256_fmadd_ps(p, r2, _mm256_add_ps(r, _mm256_set1_ps(1.f)));
  // 2^n: n in [-126, 0] here, so (n + 127) << 23 is a normal float.
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(fn), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(p, _mm256_castsi256_ps(e));
}
#endif

}  // namespace kdes::simd
