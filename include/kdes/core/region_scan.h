#pragma once
// Ball-in-window region scan of an organized point grid, PCL-free: the neighbour gather of
// the cloud kernel descriptors (features/cloud_kdes_base.h).
//
// The grid is stored column-major (x, y, z arrays, element (r, c) at c * height + r), so a
// window column is contiguous. For the window columns cmin..cmax and rows rmin..rmax, in
// column-major order, a pixel q belongs to the region when sqrt(d2) < radius, with
//   d2 = (dx * dx + dy * dy) + dz * dz,  dx = double(q.x) - double(p0.x)  (likewise y, z),
// in double (false for NaN); its row-major index r * width + c and float(d2) are appended.
// The AVX2 path (four rows at once, chosen at run time) computes d2 with the same
// operations and decides membership exactly as the scalar test, so both give the same
// lists.
#include <vector>

namespace kdes::core {

/// \brief The organised cloud as three column-major coordinate arrays.
struct RegionScanGrid {
  int width = 0, height = 0;
  std::vector<float> x, y, z;  ///< column-major, width * height each
};

/// \brief Appends the pixels of the window within `radius` of p0 (see the header comment).
/// \param g           the grid
/// \param p0          the centre (x, y, z), in double
/// \param radius      ball radius (same unit as the grid)
/// \param cmin, cmax  window columns, inclusive, inside the grid
/// \param rmin, rmax  window rows, inclusive, inside the grid
/// \param region      out (appended): row-major indices r * width + c
/// \param sqr_dist    out (appended): float(d2) of each appended pixel
void scanRegion(const RegionScanGrid& g, const double p0[3], double radius, int cmin, int cmax,
                int rmin, int rmax, std::vector<int>& region, std::vector<float>& sqr_dist);

}  // namespace kdes::core
