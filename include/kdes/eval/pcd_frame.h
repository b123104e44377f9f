#pragma once
// A .pcd point-cloud file as a frame (geometry::frameFromCloud), for recognising clouds
// from PCL pipelines and the RGB-D Object Dataset's own PCD files.
//
// Axes: "camera" (X right, Y down, Z forward), "dataset" (the RGB-D Object Dataset's PCDs:
// x right, y forward, z up) or "auto": the depth axis is whichever of y and z has the
// larger median (in a 640 x 480 view with f = 570 px a lateral offset is at most 0.56 of
// the depth, so the depth axis always has the larger median).
#include <string>
#include <vector>

#include "kdes/geometry/intrinsics.h"
#include "kdes/frames/rgbd_frame.h"

namespace kdes::eval {

/// \brief Reads `path` and projects it with `K`.
/// \param path the .pcd file.
/// \param axes "camera", "dataset" or "auto" (see above); any other value reads as camera.
/// \param K intrinsics of the projection.
/// \return the frame.
/// \throws frames::FrameError for a missing (MissingFile), unreadable
/// or empty (CorruptImage) file.
/// \throws std::runtime_error when the cloud does not project (naming the axes it
/// was read with and the --pcd-axes value of the other convention).
frames::RGBDFrame loadPcdFrame(const std::string& path, const std::string& axes,
                           const geometry::Intrinsics& K);

/// \brief The .pcd files under `dir` (recursively, following symlinked folders), in natural order.
std::vector<std::string> pcdFilesUnder(const std::string& dir);

}  // namespace kdes::eval
