#include "kdes/geometry/back_projection.h"

#include <limits>
#include <stdexcept>

#include "kdes/frames/rgbd_frame.h"

namespace kdes::geometry {

void backProject(const cv::Mat& depth, const cv::Point& top_left, const Intrinsics& K,
                 pcl::PointCloud<pcl::PointXYZRGB>& cloud, const cv::Mat& color, const cv::Mat& mask,
                 const BackProjectionOptions& options) {
  if (depth.type() != CV_16UC1) throw std::invalid_argument("backProject: depth must be CV_16UC1 millimetres");
  if (!color.empty() && (color.type() != CV_8UC3 || color.size() != depth.size()))
    throw std::invalid_argument("backProject: colour must be CV_8UC3 of the depth's size");
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != depth.size()))
    throw std::invalid_argument("backProject: mask must be CV_8UC1 of the depth's size");
  if (!(K.fx > 0) || !(K.fy > 0)) throw std::invalid_argument("backProject: focal lengths must be positive");

  const int W = depth.cols, H = depth.rows;
  cloud.width = static_cast<std::uint32_t>(W);
  cloud.height = static_cast<std::uint32_t>(H);
  cloud.points.resize(static_cast<std::size_t>(W) * H);
  cloud.is_dense = true;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double inv_fx = 1.0 / K.fx, inv_fy = 1.0 / K.fy;
  const bool use_mask = options.apply_mask && !mask.empty();
  for (int r = 0; r < H; ++r) {
    const std::uint16_t* d = depth.ptr<std::uint16_t>(r);
    const cv::Vec3b* c = color.empty() ? nullptr : color.ptr<cv::Vec3b>(r);
    const std::uint8_t* m = use_mask ? mask.ptr<std::uint8_t>(r) : nullptr;
    const double v = r + top_left.y;
    for (int col = 0; col < W; ++col) {
      pcl::PointXYZRGB& p = cloud.points[static_cast<std::size_t>(r) * W + col];
      if (c) {
        p.b = c[col][0];
        p.g = c[col][1];
        p.r = c[col][2];
      } else {
        p.r = p.g = p.b = 255;
      }
      p.a = 255;
      const double z = d[col] * 1e-3;
      if (d[col] == 0 || z < options.min_depth_m || z > options.max_depth_m || (m && m[col] == 0)) {
        p.x = p.y = p.z = nan;
        cloud.is_dense = false;
        continue;
      }
      const double u = col + top_left.x;
      p.x = static_cast<float>((u - K.cx) * z * inv_fx);
      p.y = static_cast<float>((v - K.cy) * z * inv_fy);
      p.z = static_cast<float>(z);
    }
  }
}

void backProject(const frames::RGBDFrame& frame, const Intrinsics& intrinsics, pcl::PointCloud<pcl::PointXYZRGB>& cloud,
                 const BackProjectionOptions& options) {
  backProject(frame.depth, frame.top_left, intrinsics, cloud, frame.color, frame.mask, options);
}

Eigen::Vector3f cloudExtent(const pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  bool any = false;
  for (const auto& p : cloud.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3f q = p.getVector3fMap();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    any = true;
  }
  return any ? Eigen::Vector3f(hi - lo) : Eigen::Vector3f::Zero();
}

}  // namespace kdes::geometry
