#pragma once
// The inverse of back-projection: a segmented point cloud in the camera frame (X right,
// Y down, Z forward, metres) becomes an RGB-D crop, so every descriptor (image or cloud)
// can describe clouds from a PCL pipeline. Each point is projected with the intrinsics
// to u = fx X / Z + cx, v = fy Y / Z + cy; the crop is the bounding box of the projected
// pixels; the nearest point wins a pixel (z-buffer); the mask marks pixels with a point.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "kdes/geometry/intrinsics.h"
#include "kdes/frames/rgbd_frame.h"

namespace kdes::geometry {

/// \brief Projects a segmented cloud into an RGB-D crop (the inverse of backProject).
/// \param cloud       points in the camera frame (X right, Y down, Z forward, metres);
///                    points behind the camera or non-finite are ignored.
/// \param intrinsics  of the full frame the crop is placed in.
/// \return the frame: depth CV_16UC1 millimetres (0 = no point), colour CV_8UC3 BGR, mask
///         CV_8UC1 (non-zero where a point landed), top_left in the full frame.
/// \throws std::invalid_argument when no point has a finite position in front of the
///         camera (Z > 0), or when the crop would exceed 16 Mi pixels (a cloud not in the
///         camera frame).
frames::RGBDFrame frameFromCloud(const pcl::PointCloud<pcl::PointXYZRGB>& cloud, const Intrinsics& intrinsics = Intrinsics());

}  // namespace kdes::geometry
