// Uses the installed library: parses a frame name and back-projects a tiny depth crop.
#include <kdes/geometry/back_projection.h>
#include <kdes/frames/frame_id.h>
#include <kdes/version.h>

#include <iostream>
#include <type_traits>

int main() {
  const auto id = kdes::frames::parseFrameId("coffee_mug_1_2_33");
  if (!id) return 1;
  cv::Mat depth(2, 2, CV_16UC1, cv::Scalar(1000));
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  kdes::geometry::backProject(depth, cv::Point(320, 240), kdes::geometry::Intrinsics(), cloud);
  // C++17 (structured binding, if constexpr): compiles only if kdes::kdes brings cxx_std_17.
  const auto& [category, instance] = std::pair<std::string, int>(id->category, id->instance);
  if constexpr (std::is_same_v<decltype(instance), const int>) {
    std::cout << "kdes " << KDES_VERSION_STRING << " category=" << category << " video=" << id->video
              << " points=" << cloud.size() << " z=" << cloud.at(0, 0).z << "\n";
  }
  return 0;
}
