// The EMK word-kernel exponential pass, runtime-dispatched AVX2/FMA (see word_kernel_exp.h).
#include "word_kernel_exp.h"

#include <Eigen/Core>
#include <cstdint>
#include <cstring>

#include "../core/simd.h"

namespace kdes::pooling::detail {
namespace {

int firstArgmax(const float* v, std::size_t K) {
  int best = 0;
  for (std::size_t k = 1; k < K; ++k)
    if (v[k] > v[best]) best = static_cast<int>(k);
  return best;
}

int columnGeneric(float* c, const float* n, float xn, float gamma, std::size_t K) {
  const auto size = static_cast<Eigen::Index>(K);
  Eigen::Map<Eigen::ArrayXf> col(c, size);
  const Eigen::Map<const Eigen::ArrayXf> norms(n, size);
  col = ((norms + xn - 2.f * col).max(0.f) * (-gamma)).exp();
  return firstArgmax(c, K);
}

#ifdef KDES_SIMD_X86
using simd::expCephes8;

KDES_TARGET_AVX2_FMA int columnAvx2(float* c, const float* n, float xn, float gamma, std::size_t K) {
  const __m256 vxn = _mm256_set1_ps(xn), vg = _mm256_set1_ps(-gamma), two = _mm256_set1_ps(2.f),
               zero = _mm256_setzero_ps();
  __m256 vbest = _mm256_set1_ps(-1.f);
  __m256i vidx = _mm256_setzero_si256();
  __m256i cur = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i eight = _mm256_set1_epi32(8);
  std::size_t k = 0;
  for (; k + 8 <= K; k += 8) {
    const __m256 d2 = _mm256_max_ps(
        _mm256_fnmadd_ps(two, _mm256_loadu_ps(c + k), _mm256_add_ps(_mm256_loadu_ps(n + k), vxn)), zero);
    const __m256 v = expCephes8(_mm256_mul_ps(d2, vg));
    _mm256_storeu_ps(c + k, v);
    // Strictly greater keeps the first maximum of each lane.
    const __m256 gt = _mm256_cmp_ps(v, vbest, _CMP_GT_OQ);
    vbest = _mm256_blendv_ps(vbest, v, gt);
    vidx = _mm256_blendv_epi8(vidx, cur, _mm256_castps_si256(gt));
    cur = _mm256_add_epi32(cur, eight);
  }
  alignas(32) float lane_best[8];
  alignas(32) int lane_idx[8];
  _mm256_store_ps(lane_best, vbest);
  _mm256_store_si256(reinterpret_cast<__m256i*>(lane_idx), vidx);
  float best_v = -1.f;
  int best = 0;
  for (int l = 0; l < 8; ++l)  // the first maximum over lanes = smallest index among equals
    if (lane_best[l] > best_v || (lane_best[l] == best_v && lane_idx[l] < best)) {
      best_v = lane_best[l];
      best = lane_idx[l];
    }
  if (k < K) {
    // Tail through a padded 8-wide block (same arithmetic as the main loop).
    alignas(32) float tc[8] = {0}, tn[8] = {0};
    const std::size_t rest = K - k;
    std::memcpy(tc, c + k, rest * sizeof(float));
    std::memcpy(tn, n + k, rest * sizeof(float));
    const __m256 d2 = _mm256_max_ps(
        _mm256_fnmadd_ps(two, _mm256_load_ps(tc), _mm256_add_ps(_mm256_load_ps(tn), vxn)), zero);
    _mm256_store_ps(tc, expCephes8(_mm256_mul_ps(d2, vg)));
    std::memcpy(c + k, tc, rest * sizeof(float));
    for (std::size_t t = 0; t < rest; ++t)
      if (tc[t] > best_v) {
        best_v = tc[t];
        best = static_cast<int>(k + t);
      }
  }
  return best;
}

#endif

}  // namespace

bool wordKernelExpUsesAvx2() { return simd::haveAvx2Fma(); }

int wordKernelColumn(float* c, const float* word_sqnorms, float xn, float gamma, std::size_t K) {
  if (K == 0) return 0;
#ifdef KDES_SIMD_X86
  if (wordKernelExpUsesAvx2()) return columnAvx2(c, word_sqnorms, xn, gamma, K);
#endif
  return columnGeneric(c, word_sqnorms, xn, gamma, K);
}

}  // namespace kdes::pooling::detail
