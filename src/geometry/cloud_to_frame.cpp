#include "kdes/geometry/cloud_to_frame.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace kdes::geometry {

frames::RGBDFrame frameFromCloud(const pcl::PointCloud<pcl::PointXYZRGB>& cloud, const Intrinsics& K) {
  struct Px {
    int u, v;
    float z;
    std::size_t i;
  };
  std::vector<Px> px;
  int u0 = std::numeric_limits<int>::max(), v0 = u0, u1 = std::numeric_limits<int>::min(), v1 = u1;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0) continue;
    const int u = static_cast<int>(std::lround(K.fx * p.x / p.z + K.cx));
    const int v = static_cast<int>(std::lround(K.fy * p.y / p.z + K.cy));
    if (std::abs(u) > 100000 || std::abs(v) > 100000) continue;
    px.push_back({u, v, p.z, i});
    u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
  }
  if (px.empty()) throw std::invalid_argument("frameFromCloud: no finite point in front of the camera");
  frames::RGBDFrame f;
  const int W = u1 - u0 + 1, H = v1 - v0 + 1;
  if (static_cast<long>(W) * H > 16L * 1024 * 1024)
    throw std::invalid_argument("frameFromCloud: the cloud projects to a " + std::to_string(W) + "x" + std::to_string(H) +
                                " crop; is it in the camera frame (Z forward, metres)?");
  f.depth = cv::Mat(H, W, CV_16UC1, cv::Scalar(0));
  f.color = cv::Mat(H, W, CV_8UC3, cv::Scalar(0, 0, 0));
  f.mask = cv::Mat(H, W, CV_8UC1, cv::Scalar(0));
  f.top_left = cv::Point(u0, v0);
  f.has_location = true;
  for (const Px& q : px) {
    const int r = q.v - v0, c = q.u - u0;
    const int mm = static_cast<int>(std::lround(q.z * 1000.0));
    if (mm <= 0 || mm > 65535) continue;
    std::uint16_t& d = f.depth.at<std::uint16_t>(r, c);
    if (d != 0 && d <= mm) continue;
    d = static_cast<std::uint16_t>(mm);
    const auto& p = cloud[q.i];
    f.color.at<cv::Vec3b>(r, c) = cv::Vec3b(p.b, p.g, p.r);
    f.mask.at<std::uint8_t>(r, c) = 255;
  }
  return f;
}

}  // namespace kdes::geometry
