#include "kdes/eval/frame_statistics.h"

#include <algorithm>
#include <stdexcept>

#include "kdes/geometry/back_projection.h"

namespace kdes::eval {

FrameStatistics frameStatistics(const frames::RGBDFrame& frame, const geometry::Intrinsics& K,
                                bool with_extent) {
  FrameStatistics s;
  s.width = frame.width();
  s.height = frame.height();
  const double n = static_cast<double>(frame.depth.total());
  s.valid_depth = cv::countNonZero(frame.depth) / n;
  s.in_mask = cv::countNonZero(frame.mask) / n;
  if (with_extent) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    geometry::BackProjectionOptions opt;
    opt.apply_mask = true;
    geometry::backProject(frame, K, cloud, opt);
    s.extent = geometry::cloudExtent(cloud);
  }
  return s;
}

Spread spreadOf(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("spreadOf: no values");
  std::sort(values.begin(), values.end());
  return {values.front(), values[values.size() / 2], values.back()};
}

}  // namespace kdes::eval
