#pragma once
// The output of every local (patch or keypoint) descriptor in kdes: one column per
// patch, that column's position in the image it was computed on, and that image's size.
// EMK pooling needs all three (the spatial pyramid is laid over the image extent).
#include <Eigen/Core>

namespace kdes {

/// \brief The local descriptors of one image or cloud: values, positions, image size.
struct LocalDescriptors {
  /// \brief dim x N, one descriptor per column (float32; projections are learned in double).
  Eigen::MatrixXf values;
  /// \brief 2 x N pixel positions (row 0 = x = column, row 1 = y = row), 0-based, continuous:
  /// a 16 x 16 patch with top-left (c, r) sits at (c + 7.5, r + 7.5).
  Eigen::Matrix2Xf positions;
  int image_width = 0;
  int image_height = 0;

  int dim() const { return static_cast<int>(values.rows()); }
  int size() const { return static_cast<int>(values.cols()); }
  bool empty() const { return values.cols() == 0; }
};

}  // namespace kdes
