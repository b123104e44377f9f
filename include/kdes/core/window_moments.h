#pragma once
// Depth-band window moments of an organized point grid, PCL-free: the hot loop of
// DepthNormalEstimation (features/depth_normals.h).
//
// For a centre pixel (r0, c0) with point c and band depth b0 (its depth as the band test
// sees it), the window is the pixels (r, c) with |r - r0| <= w, |c - c0| <= w inside the
// grid; a window pixel q counts when |b(q) - b0| < band_fraction * b0 (false for NaN). The
// moments are, over the counted pixels in row-major order,
//   s = sum (q - c),  S = sum (q - c)(q - c)^T  (6 values: xx xy xz yy yz zz),  n = count,
// in double, q - c computed as double(q) - double(c), each sum accumulated in that order.
//
// Speed: four horizontally adjacent centres are done at once in the four lanes of an AVX2
// double vector (chosen at run time with __builtin_cpu_supports; plain multiplies and adds,
// no FMA). Each lane performs exactly the scalar operation sequence of its own centre (the
// window pixels of a lane are visited in the same order; a pixel outside the band, or
// outside the grid, adds +0.0, which leaves every sum bit-identical), so results do not
// depend on the grouping or on the instruction set.
#include <cstddef>
#include <vector>

namespace kdes::core {

struct WindowMoments {
  double sx = 0, sy = 0, sz = 0;
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  int n = 0;
};

class BandWindowGrid {
 public:
  /// \brief A width x height grid, windows of half size `half_window` (>= 0).
  BandWindowGrid(int width, int height, int half_window);

  /// \brief Pixel (row-major index) point and band depth; unset pixels are NaN (never counted).
  void set(std::size_t pixel, float x, float y, float z, double band_depth) {
    const std::size_t r = pixel / static_cast<std::size_t>(W_),
                      c = pixel % static_cast<std::size_t>(W_);
    const std::size_t k = r * stride_ + c + static_cast<std::size_t>(pad_);
    x_[k] = x, y_[k] = y, z_[k] = z, b_[k] = band_depth;
  }

  /// \brief Moments of `lanes` (1..4) centres (row, col), (row, col + 1), ... in the same row
  /// (col + lanes <= width), with band = band_fraction * b0 per centre.
  void moments(int row, int col, int lanes, double band_fraction, WindowMoments* out) const;
  /// \brief Same, one centre at a time with scalar code (reference for tests).
  void momentsScalar(int row, int col, double band_fraction, WindowMoments& out) const;

  int width() const { return W_; }
  int height() const { return H_; }

 private:
  int W_, H_, w_, pad_;
  std::size_t stride_;
  std::vector<float> x_, y_, z_;
  std::vector<double> b_;
};

}  // namespace kdes::core
