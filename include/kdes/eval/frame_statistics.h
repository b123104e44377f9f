#pragma once
// Per-frame statistics of a dataset (what kdes_info prints): the crop's size, the fraction
// of pixels with a depth reading and inside the mask, and the extent in metres of the
// masked object back-projected (geometry::backProject with the default intrinsics).
#include <Eigen/Core>
#include <vector>

#include "kdes/geometry/intrinsics.h"
#include "kdes/frames/rgbd_frame.h"

namespace kdes::eval {

/// \brief Statistics of one frame (see the header comment).
struct FrameStatistics {
  /// \brief Crop width and height in pixels.
  int width = 0, height = 0;
  double valid_depth = 0;                            ///< fraction of pixels with depth > 0
  double in_mask = 0;                                ///< fraction of pixels inside the mask
  Eigen::Vector3f extent = Eigen::Vector3f::Zero();  ///< x, y, z (m); with_extent only
};

/// \brief The statistics of `frame`.
/// \param frame the frame.
/// \param K intrinsics used for the back-projection.
/// \param with_extent also back-project the masked frame and measure it (the slow part).
/// \return size, valid-depth and in-mask fractions, and the extent when asked for.
FrameStatistics frameStatistics(const frames::RGBDFrame& frame, const geometry::Intrinsics& K,
                                bool with_extent);

/// \brief Minimum, median and maximum of a list of values.
struct Spread {
  double min = 0, median = 0, max = 0;  ///< median: the upper middle value of an even count
};
/// \brief The spread of a non-empty list.
/// \param values the values (taken by value, reordered).
/// \throws std::invalid_argument when empty.
Spread spreadOf(std::vector<double> values);

}  // namespace kdes::eval
