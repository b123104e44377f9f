#pragma once
// Back-projection of a depth crop into an organized point cloud.
//
// Camera frame: X right, Y down, Z forward (optical axis), metres. A crop pixel at
// 0-based (row r, column c) with top-left (x0, y0) in the full frame sits at full-frame
// pixel (u, v) = (c + x0, r + y0) and depth z = depth[r, c] / 1000:
//   X = (u - cx) z / fx,   Y = (v - cy) z / fy,   Z = z.
// The dataset's own PCD files use (x, y, z)_pcd = (X, Z, -Y) (SOURCE.md of the PCD sample).
#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "kdes/geometry/intrinsics.h"

namespace kdes::frames {
struct RGBDFrame;
}

namespace kdes::geometry {

/// \brief What backProject keeps of the depth map.
struct BackProjectionOptions {
  /// Points outside the mask (mask == 0) become NaN. Off by default: descriptors see the
  /// whole crop, as the reference package does.
  bool apply_mask = false;
  /// Depth readings outside [min_depth_m, max_depth_m] are treated as missing.
  double min_depth_m = 0.0;
  double max_depth_m = 10.0;
};

/// \brief Back-projects a depth crop into an organized cloud (the maths in the header comment).
/// \param depth       CV_16UC1, millimetres, 0 = no reading; the crop.
/// \param top_left    the crop's top-left pixel in the full frame.
/// \param intrinsics  of the full frame (fx, fy > 0).
/// \param cloud       output, replaced: width x height = the crop's, metres; invalid depth
///                    gives NaN x, y, z and makes is_dense false.
/// \param color       CV_8UC3 BGR of the depth's size, or empty (points are then white).
/// \param mask        CV_8UC1 of the depth's size, or empty; used with options.apply_mask.
/// \throws std::invalid_argument for a depth that is not CV_16UC1, a colour or mask of the
///         wrong type or size, or a focal length that is not positive.
void backProject(const cv::Mat& depth, const cv::Point& top_left, const Intrinsics& intrinsics,
                 pcl::PointCloud<pcl::PointXYZRGB>& cloud, const cv::Mat& color = cv::Mat(),
                 const cv::Mat& mask = cv::Mat(),
                 const BackProjectionOptions& options = BackProjectionOptions());

/// \brief Back-projects a loaded frame (its depth, colour, mask and top-left).
/// \throws as the cv::Mat overload.
void backProject(const frames::RGBDFrame& frame, const Intrinsics& intrinsics,
                 pcl::PointCloud<pcl::PointXYZRGB>& cloud,
                 const BackProjectionOptions& options = BackProjectionOptions());

/// \brief Axis-aligned extent (max - min per axis, metres) of the finite points; zeros if none.
Eigen::Vector3f cloudExtent(const pcl::PointCloud<pcl::PointXYZRGB>& cloud);

}  // namespace kdes::geometry
