// kdes_info: summary of an RGB-D Object Dataset folder and per-frame statistics
// (crop size, fraction of valid depth, back-projected extent in metres).
// Exit codes: 0 ok, 1 usage, 2 input error, 3 some frames could not be loaded.
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "app_common.h"
#include "kdes/eval/frame_statistics.h"
#include "kdes/geometry/intrinsics.h"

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
    std::cerr << "kdes_info: " << kdes::eval::whyNoFrames(scanned, ds_flags.filter) << "\n";
    return kdes::app::kInputError;
  }

  std::cout << "\n" << std::left << std::setw(28) << "frame" << std::right << std::setw(10) << "size"
            << std::setw(8) << "valid" << std::setw(8) << "mask" << std::setw(22) << "extent x,y,z (m)" << "\n";
  int failed = 0;
  std::vector<double> valid_fracs;
  const kdes::geometry::Intrinsics K;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    kdes::frames::RGBDFrame f;
    try {
      f = ds.load(i);
    } catch (const std::exception& e) {
      std::cerr << "kdes_info: skipped frame: " << e.what() << "\n";
      ++failed;
      continue;
    }
    const bool print = max_frames == 0 || static_cast<int>(i) < max_frames;
    const kdes::eval::FrameStatistics st = kdes::eval::frameStatistics(f, K, print);
    valid_fracs.push_back(st.valid_depth);
    if (print) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.3f", st.extent.x(), st.extent.y(), st.extent.z());
      std::cout << std::left << std::setw(28) << f.id.name() << std::right << std::setw(10)
                << (std::to_string(st.width) + "x" + std::to_string(st.height)) << std::setw(8)
                << std::fixed << std::setprecision(3) << st.valid_depth << std::setw(8) << st.in_mask << std::setw(22)
                << buf << "\n";
    }
  }
  if (max_frames != 0 && ds.size() > static_cast<std::size_t>(max_frames))
    std::cout << "... " << ds.size() - max_frames << " more frames (--frames 0 prints all)\n";
  if (!valid_fracs.empty()) {
    const kdes::eval::Spread v = kdes::eval::spreadOf(valid_fracs);
    std::cout << "valid-depth fraction over " << valid_fracs.size() << " frames: min " << v.min << ", median "
              << v.median << ", max " << v.max << "\n";
  }
  if (failed > 0) {
    std::cerr << "kdes_info: " << failed << " frame(s) could not be loaded\n";
    return kdes::app::kPartialFailure;
  }
  return kdes::app::kOk;
}
