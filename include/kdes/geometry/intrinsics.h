#pragma once
// Pinhole intrinsics of the full camera frame. Defaults: the RGB-D Object Dataset's
// Kinect (f = 570.3 px, principal point (320, 240) in the 640x480 frame), the values its
// own point clouds were made with (shared/data/rgbd-object-pcd-sample/SOURCE.md).
namespace kdes::geometry {

/// \brief Pinhole camera of the full frame (pixels; the crop's top-left places a crop in it).
struct Intrinsics {
  double fx = 570.3;  ///< focal length in pixels, x
  double fy = 570.3;  ///< focal length in pixels, y
  double cx = 320.0;  ///< principal point column, 0-based full-frame pixels
  double cy = 240.0;  ///< principal point row, 0-based full-frame pixels
  int width = 640;    ///< full frame width, pixels
  int height = 480;   ///< full frame height, pixels
};

}  // namespace kdes::geometry
