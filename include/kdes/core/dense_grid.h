#pragma once
// The centred dense grid of patches used by every dense descriptor: patches of
// patch_size x patch_size pixels every `step` pixels, the grid offset so the unused
// margin is split evenly: offset = floor(((W - patch) mod step) / 2), same for rows.
// The reference package's defaults: patch 16, step 8.
#include <Eigen/Core>
#include <vector>

namespace kdes::core {

/// \brief One patch of the dense grid.
struct GridPatch {
  int x = 0;  ///< top-left column, 0-based
  int y = 0;  ///< top-left row, 0-based
  /// \brief Centre in continuous pixel coordinates: (x + (patch - 1) / 2, y + (patch - 1) / 2).
  float cx = 0.f, cy = 0.f;
};

/// \brief Patches in the reference's order (y fastest: all rows of the first column, then the
/// next column). Empty when the image is smaller than a patch in either direction.
/// \param width, height  image size in pixels
/// \param patch_size     side of the square patches (package: 16)
/// \param step           grid spacing (package: 8); the grid is centred, offset
///                       floor(((width - patch_size) mod step) / 2) (likewise vertically)
std::vector<GridPatch> denseGrid(int width, int height, int patch_size = 16, int step = 8);

}  // namespace kdes::core
