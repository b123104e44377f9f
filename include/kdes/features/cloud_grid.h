#pragma once
// The reference package's dense keypoint grid on an organized cloud (kdes_2.0
// sizekdes_dense / normalkdes_dense), the default keypoints of the cloud descriptors.
//
// With window w (40) and step g (8), h = round(w / 2) = 20, the reference pixels are, in
// 0-based (column, row):
//   col = floor(((W - h) mod g) / 2) + (h - 1) + g i,  col <= W - 1   (rows alike)
// and each keypoint's region is the window of columns col - (h - 1) .. col + w - h + 1 (41
// pixels for w = 40, clipped to the cloud), so a reference pixel is not the window's centre. When
// (W - h) mod g == 0 the last reference column is the cloud's last column W - 1 (the
// package's "edge quirk"; its golden positions read W + 0.5, 1-based). Keypoints come in
// the package's order: row index fastest, then column.
#include <vector>

namespace kdes {

/** \brief Pixels of a keypoint's window before and after its reference pixel. */
struct CloudGridWindow {
  int before = 19;  ///< pixels before the reference pixel (h - 1)
  int after = 21;   ///< pixels after it (w - h + 1)
  /** \brief The window of the package for a window size.
    * \param[in] window window size w (package 40)
    */
  static CloudGridWindow forSize(int window) {
    const int h = (window + 1) / 2;  // MATLAB round(w / 2) for w >= 0
    return {h - 1, window - h + 1};
  }
};

/** \brief Linear pixel indices (row * width + col) of the grid's reference pixels, package
  * order, before any validity filtering. Empty when the cloud is narrower or shorter than
  * h = round(window / 2) pixels.
  * \param[in] width cloud width in pixels
  * \param[in] height cloud height in pixels
  * \param[in] step grid step g (package 8)
  * \param[in] window window size w (package 40)
  */
std::vector<int> denseCloudGrid(int width, int height, int step = 8, int window = 40);

}  // namespace kdes
