// Depth-band window moments (see kdes/core/window_moments.h). PCL-free: the AVX2 code
// below is compiled for that target only inside this translation unit.
#include "kdes/core/window_moments.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "simd.h"

namespace kdes::core {

BandWindowGrid::BandWindowGrid(int width, int height, int half_window)
    : W_(width), H_(height), w_(half_window), pad_(half_window) {
  if (width < 1 || height < 1 || half_window < 0)
    throw std::invalid_argument(
        "BandWindowGrid: need a positive grid size and half window >= 0 (got " +
        std::to_string(width) + " x " + std::to_string(height) + ", half window " +
        std::to_string(half_window) + ")");
  // Left pad w, right pad w + 3: a 4-lane window row starting anywhere in the grid stays
  // inside the row's storage.
  stride_ = static_cast<std::size_t>(W_) + 2 * static_cast<std::size_t>(w_) + 3;
  const std::size_t total = stride_ * static_cast<std::size_t>(H_);
  const float fnan = std::numeric_limits<float>::quiet_NaN();
  x_.assign(total, fnan);
  y_.assign(total, fnan);
  z_.assign(total, fnan);
  b_.assign(total, std::numeric_limits<double>::quiet_NaN());
}

void BandWindowGrid::momentsScalar(int row, int col, double band_fraction, WindowMoments& m) const {
  m = WindowMoments();
  const std::size_t ck =
      static_cast<std::size_t>(row) * stride_ + static_cast<std::size_t>(col + pad_);
  const double cx = x_[ck], cy = y_[ck], cz = z_[ck];
  const double b0 = b_[ck];
  const double band = b0 * band_fraction;
  const int rmin = std::max(0, row - w_), rmax = std::min(H_ - 1, row + w_);
  const int cmin = std::max(0, col - w_), cmax = std::min(W_ - 1, col + w_);
  for (int r = rmin; r <= rmax; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * stride_ + static_cast<std::size_t>(pad_);
    for (int c = cmin; c <= cmax; ++c) {
      const std::size_t k = base + static_cast<std::size_t>(c);
      if (std::fabs(b_[k] - b0) < band) {  // false for NaN
        const double dx = double(x_[k]) - cx, dy = double(y_[k]) - cy, dz = double(z_[k]) - cz;
        m.sx += dx, m.sy += dy, m.sz += dz;
        m.xx += dx * dx, m.xy += dx * dy, m.xz += dx * dz, m.yy += dy * dy, m.yz += dy * dz,
            m.zz += dz * dz;
        ++m.n;
      }
    }
  }
}

#ifdef KDES_SIMD_X86
namespace {

// Four centres (row, col + l), l = 0..3: lane l of every vector belongs to centre l. The
// window column offset d runs over -w..w for all lanes at once, so lane l reads pixel
// col + l + d: four consecutive pixels, one unaligned load. Masked pixels contribute +0.0.
KDES_TARGET_AVX2 void moments4Avx2(const float* X, const float* Y, const float* Z,
                                                  const double* B, std::size_t stride, int pad,
                                                  int H, int w, int row, int col,
                                                  double band_fraction, WindowMoments* out) {
  const std::size_t ck =
      static_cast<std::size_t>(row) * stride + static_cast<std::size_t>(col + pad);
  const __m256d cx = _mm256_cvtps_pd(_mm_loadu_ps(X + ck));
  const __m256d cy = _mm256_cvtps_pd(_mm_loadu_ps(Y + ck));
  const __m256d cz = _mm256_cvtps_pd(_mm_loadu_ps(Z + ck));
  const __m256d b0 = _mm256_loadu_pd(B + ck);
  const __m256d band = _mm256_mul_pd(b0, _mm256_set1_pd(band_fraction));
  const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d one = _mm256_set1_pd(1.0);
  __m256d sx = _mm256_setzero_pd(), sy = sx, sz = sx, xx = sx, xy = sx, xz = sx, yy = sx, yz = sx,
          zz = sx, n = sx;
  const int rmin = std::max(0, row - w), rmax = std::min(H - 1, row + w);
  for (int r = rmin; r <= rmax; ++r) {
    const std::size_t base =
        static_cast<std::size_t>(r) * stride + static_cast<std::size_t>(col + pad - w);
    for (int d = 0; d <= 2 * w; ++d) {
      const std::size_t k = base + static_cast<std::size_t>(d);
      const __m256d diff = _mm256_and_pd(_mm256_sub_pd(_mm256_loadu_pd(B + k), b0), abs_mask);
      const __m256d in = _mm256_cmp_pd(diff, band, _CMP_LT_OQ);  // false for NaN
      const __m256d dx = _mm256_and_pd(_mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(X + k)), cx), in);
      const __m256d dy = _mm256_and_pd(_mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(Y + k)), cy), in);
      const __m256d dz = _mm256_and_pd(_mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(Z + k)), cz), in);
      sx = _mm256_add_pd(sx, dx);
      sy = _mm256_add_pd(sy, dy);
      sz = _mm256_add_pd(sz, dz);
      xx = _mm256_add_pd(xx, _mm256_mul_pd(dx, dx));
      xy = _mm256_add_pd(xy, _mm256_mul_pd(dx, dy));
      xz = _mm256_add_pd(xz, _mm256_mul_pd(dx, dz));
      yy = _mm256_add_pd(yy, _mm256_mul_pd(dy, dy));
      yz = _mm256_add_pd(yz, _mm256_mul_pd(dy, dz));
      zz = _mm256_add_pd(zz, _mm256_mul_pd(dz, dz));
      n = _mm256_add_pd(n, _mm256_and_pd(one, in));
    }
  }
  alignas(32) double v[10][4];
  _mm256_store_pd(v[0], sx);
  _mm256_store_pd(v[1], sy);
  _mm256_store_pd(v[2], sz);
  _mm256_store_pd(v[3], xx);
  _mm256_store_pd(v[4], xy);
  _mm256_store_pd(v[5], xz);
  _mm256_store_pd(v[6], yy);
  _mm256_store_pd(v[7], yz);
  _mm256_store_pd(v[8], zz);
  _mm256_store_pd(v[9], n);
  for (int l = 0; l < 4; ++l) {
    WindowMoments& m = out[l];
    m.sx = v[0][l], m.sy = v[1][l], m.sz = v[2][l];
    m.xx = v[3][l], m.xy = v[4][l], m.xz = v[5][l], m.yy = v[6][l], m.yz = v[7][l], m.zz = v[8][l];
    m.n = static_cast<int>(v[9][l]);
  }
}


}  // namespace
#endif

void BandWindowGrid::moments(int row, int col, int lanes, double band_fraction,
                             WindowMoments* out) const {
#ifdef KDES_SIMD_X86
  if (lanes > 1 && simd::haveAvx2()) {
    WindowMoments tmp[4];
    moments4Avx2(x_.data(), y_.data(), z_.data(), b_.data(), stride_, pad_, H_, w_, row, col,
                 band_fraction, tmp);
    for (int l = 0; l < lanes; ++l) out[l] = tmp[l];
    return;
  }
#endif
  for (int l = 0; l < lanes; ++l) momentsScalar(row, col + l, band_fraction, out[l]);
}

}  // namespace kdes::core
