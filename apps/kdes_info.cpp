// kdes_info: summary of an RGB-D Object Dataset folder and per-frame statistics
// (crop size, fraction of valid depth, back-projected extent in metres).
// Exit codes: 0 ok, 1 usage, 2 input error, 3 some frames could not be loaded.
#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "app_common.h"
#include "kdes/geometry/back_projection.h"

int main(int argc, char** argv) {
  CLI::App app{"Summarise an RGB-D Object Dataset folder (category/instance/<frame files>)"};
  app.footer(
      "Examples:\n"
      "  kdes_info data/synthetic\n"
      "  kdes_info ../shared/data/rgbd-object-sample --subsample 5 --instance apple_1 --frames 0\n"
      "Exit codes: 0 ok, 1 usage, 2 input error, 3 some frames failed to load.");
  kdes::app::setupApp(app);
  std::string root;
  kdes::app::DatasetFlags ds_flags;
  int max_frames = 10;
  app.add_option("DATASET_DIR", root, "dataset root")->required();
  ds_flags.add(app);
  app.add_option("--frames", max_frames, "print per-frame statistics for the first N frames (0 = all)");
  if (int rc = kdes::app::parse(app, argc, argv); rc >= 0) return rc;

  kdes::frames::Dataset ds, scanned;
  try {
    scanned = kdes::frames::Dataset::scan(root);
    ds = scanned.filtered(ds_flags.filter);
  } catch (const std::exception& e) {
    std::cerr << "kdes_info: " << e.what() << "\n";
    return kdes::app::kInputError;
  }
  ds.printSummary(std::cout);
  if (ds.empty()) {
    std::cerr << "kdes_info: " << ds_flags.whyEmpty(scanned) << "\n";
    return kdes::app::kInputError;
  }

  std::cout << "\n" << std::left << std::setw(28) << "frame" << std::right << std::setw(10) << "size"
            << std::setw(8) << "valid" << std::setw(8) << "mask" << std::setw(22) << "extent x,y,z (m)" << "\n";
  int failed = 0;
  std::vector<double> valid_fracs;
  const kdes::geometry::Intrinsics K;
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    kdes::frames::RGBDFrame f;
    try {
      f = ds.load(i);
    } catch (const std::exception& e) {
      std::cerr << "kdes_info: skipped frame: " << e.what() << "\n";
      ++failed;
      continue;
    }
    const double n = static_cast<double>(f.depth.total());
    const double valid = cv::countNonZero(f.depth) / n;
    const double in_mask = cv::countNonZero(f.mask) / n;
    valid_fracs.push_back(valid);
    if (max_frames == 0 || static_cast<int>(i) < max_frames) {
      kdes::geometry::BackProjectionOptions opt;
      opt.apply_mask = true;
      kdes::geometry::backProject(f, K, cloud, opt);
      const Eigen::Vector3f ext = kdes::geometry::cloudExtent(cloud);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.3f", ext.x(), ext.y(), ext.z());
      std::cout << std::left << std::setw(28) << f.id.name() << std::right << std::setw(10)
                << (std::to_string(f.width()) + "x" + std::to_string(f.height())) << std::setw(8)
                << std::fixed << std::setprecision(3) << valid << std::setw(8) << in_mask << std::setw(22)
                << buf << "\n";
    }
  }
  if (max_frames != 0 && ds.size() > static_cast<std::size_t>(max_frames))
    std::cout << "... " << ds.size() - max_frames << " more frames (--frames 0 prints all)\n";
  if (!valid_fracs.empty()) {
    std::sort(valid_fracs.begin(), valid_fracs.end());
    std::cout << "valid-depth fraction over " << valid_fracs.size() << " frames: min " << valid_fracs.front()
              << ", median " << valid_fracs[valid_fracs.size() / 2] << ", max " << valid_fracs.back() << "\n";
  }
  if (failed > 0) {
    std::cerr << "kdes_info: " << failed << " frame(s) could not be loaded\n";
    return 3;
  }
  return 0;
}
