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

/// Throws std::invalid_argument when no point has a finite position in front of the
/// camera (Z > 0). Points behind the camera or non-finite are ignored.
frames::RGBDFrame frameFromCloud(const pcl::PointCloud<pcl::PointXYZRGB>& cloud, const Intrinsics& intrinsics = Intrinsics());

}  // namespace kdes::geometry
