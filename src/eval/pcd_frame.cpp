#include "kdes/eval/pcd_frame.h"

#include <pcl/conversions.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "kdes/geometry/cloud_to_frame.h"
#include "kdes/frames/dataset.h"
#include "kdes/frames/frame_error.h"
#include "pcd_reader.h"

namespace fs = std::filesystem;

namespace kdes::eval {

frames::RGBDFrame loadPcdFrame(const std::string& path, const std::string& axes,
                           const geometry::Intrinsics& K) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  if (!fs::exists(path))
    throw frames::FrameError(frames::FrameError::Kind::MissingFile, path, "file does not exist");
  // Read the untyped cloud first: PCL's typed conversion indexes
  // point 0 of an empty cloud (undefined behaviour in PCL 1.13).
  pcl::PCLPointCloud2 blob;
  const std::string unreadable = detail::readPcdBlob(path, blob);
  if (!unreadable.empty()) throw frames::FrameError(frames::FrameError::Kind::CorruptImage, path, unreadable);
  if (static_cast<std::uint64_t>(blob.width) * blob.height == 0 || blob.data.empty())
    throw frames::FrameError(frames::FrameError::Kind::CorruptImage, path, "PCD file holds no points");
  pcl::fromPCLPointCloud2(blob, cloud);
  bool dataset_axes = axes == "dataset";
  if (axes == "auto") {
    std::vector<float> ys, zs;
    for (const auto& p : cloud)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
        ys.push_back(p.y), zs.push_back(p.z);
    if (!ys.empty()) {
      const std::size_t m = ys.size() / 2;
      std::nth_element(ys.begin(), ys.begin() + static_cast<long>(m), ys.end());
      std::nth_element(zs.begin(), zs.begin() + static_cast<long>(m), zs.end());
      dataset_axes = ys[m] > zs[m];
    }
  }
  if (dataset_axes)
    for (auto& p : cloud) {
      const float x = p.x, y = p.y, z = p.z;
      p.x = x, p.y = -z, p.z = y;
    }
  try {
    return geometry::frameFromCloud(cloud, K);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(
        path + ": " + e.what() + " (read with --pcd-axes " + (dataset_axes ? "dataset" : "camera") +
        "; the other convention is --pcd-axes " + (dataset_axes ? "camera" : "dataset") + ")");
  }
}

std::vector<std::string> pcdFilesUnder(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir,
                                      fs::directory_options::follow_directory_symlink |
                                          fs::directory_options::skip_permission_denied,
                                      ec),
      end;
  for (; !ec && it != end; it.increment(ec)) {
    if (it.depth() > 8) it.disable_recursion_pending();  // symlink loops
    if (it->path().extension() == ".pcd") out.push_back(it->path().string());
  }
  std::sort(out.begin(), out.end(), frames::naturalLess);
  return out;
}

}  // namespace kdes::eval
