// Ball-in-window region scan (see kdes/core/region_scan.h). PCL-free.
#include "kdes/core/region_scan.h"

#include <cmath>
#include <cstddef>

#include "simd.h"

namespace kdes::core {

namespace {

// Membership as `sqrt(d2) < radius`: sqrt is correctly rounded, so d2 clearly below or
// above radius^2 (relative margin 1e-9, far wider than the rounding of radius^2 and of
// sqrt) decides without the square root; only d2 within the margin takes the exact test.
struct Ball {
  double rad, in, out;
  explicit Ball(double r) : rad(r), in(r * r * (1.0 - 1e-9)), out(r * r * (1.0 + 1e-9)) {}
  bool contains(double d2) const {
    return d2 < in || (!(d2 > out) && std::sqrt(d2) < rad);
  }  // false for NaN
};

void scanScalar(const RegionScanGrid& g, const double* p0, const Ball& ball, int c, int r0, int r1,
                std::vector<int>& region, std::vector<float>& sqr_dist) {
  const std::size_t base = static_cast<std::size_t>(c) * static_cast<std::size_t>(g.height);
  for (int r = r0; r <= r1; ++r) {
    const std::size_t k = base + static_cast<std::size_t>(r);
    const double dx = double(g.x[k]) - p0[0], dy = double(g.y[k]) - p0[1],
                 dz = double(g.z[k]) - p0[2];
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (ball.contains(d2)) {
      region.push_back(r * g.width + c);
      sqr_dist.push_back(static_cast<float>(d2));
    }
  }
}

#ifdef KDES_SIMD_X86
KDES_TARGET_AVX2 void scanAvx2(const RegionScanGrid& g, const double* p0,
                                              const Ball& ball, int cmin, int cmax, int rmin,
                                              int rmax, std::vector<int>& region,
                                              std::vector<float>& sqr_dist) {
  const __m256d px = _mm256_set1_pd(p0[0]), py = _mm256_set1_pd(p0[1]), pz = _mm256_set1_pd(p0[2]);
  const __m256d in = _mm256_set1_pd(ball.in), out = _mm256_set1_pd(ball.out);
  alignas(32) double d2v[4];
  for (int c = cmin; c <= cmax; ++c) {
    const std::size_t base = static_cast<std::size_t>(c) * static_cast<std::size_t>(g.height);
    const float* X = g.x.data() + base;
    const float* Y = g.y.data() + base;
    const float* Z = g.z.data() + base;
    int r = rmin;
    for (; r + 4 <= rmax + 1; r += 4) {
      const __m256d dx = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(X + r)), px);
      const __m256d dy = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(Y + r)), py);
      const __m256d dz = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(Z + r)), pz);
      const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      // Lanes clearly inside, and lanes needing the exact test (not clearly outside, not NaN).
      const int sure = _mm256_movemask_pd(_mm256_cmp_pd(d2, in, _CMP_LT_OQ));
      const int maybe = _mm256_movemask_pd(_mm256_cmp_pd(d2, out, _CMP_LE_OQ));
      if (!maybe) continue;
      _mm256_store_pd(d2v, d2);
      for (int l = 0; l < 4; ++l) {
        if (!((maybe >> l) & 1)) continue;
        if (((sure >> l) & 1) || std::sqrt(d2v[l]) < ball.rad) {
          region.push_back((r + l) * g.width + c);
          sqr_dist.push_back(static_cast<float>(d2v[l]));
        }
      }
    }
    if (r <= rmax) scanScalar(g, p0, ball, c, r, rmax, region, sqr_dist);
  }
}

#endif

}  // namespace

void scanRegion(const RegionScanGrid& g, const double p0[3], double radius, int cmin, int cmax,
                int rmin, int rmax, std::vector<int>& region, std::vector<float>& sqr_dist) {
  const Ball ball(radius);
#ifdef KDES_SIMD_X86
  if (simd::haveAvx2()) {
    scanAvx2(g, p0, ball, cmin, cmax, rmin, rmax, region, sqr_dist);
    return;
  }
#endif
  for (int c = cmin; c <= cmax; ++c) scanScalar(g, p0, ball, c, rmin, rmax, region, sqr_dist);
}

}  // namespace kdes::core
