// kdes_predict: classify frames (a dataset folder, single frames, or .pcd clouds) with a
// recogniser trained by kdes_train.
#include <omp.h>

#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <map>

#include "app_common.h"
#include "kdes/eval/metrics.h"
#include "kdes/geometry/cloud_to_frame.h"
#include "kdes/pipeline/recognizer.h"

namespace fs = std::filesystem;
using namespace kdes;

namespace {

struct Item {
  std::string name;  // frame id or file
  std::function<frames::RGBDFrame()> load;
  std::optional<frames::FrameId> id;
};

/// The .pcd files under `dir` (recursively, following symlinked folders), in natural order.
std::vector<std::string> pcdFiles(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::follow_directory_symlink |
                                               fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    if (it.depth() > 8) it.disable_recursion_pending();  // symlink loops
    if (it->path().extension() == ".pcd") out.push_back(it->path().string());
  }
  std::sort(out.begin(), out.end(), frames::naturalLess);
  return out;
}

/// Reads a .pcd cloud and turns it into a frame (geometry::frameFromCloud). Axes:
/// "camera" (X right, Y down, Z forward), "dataset" (the RGB-D Object Dataset's PCDs:
/// x right, y forward, z up) or "auto": the depth axis is whichever of y and z has the
/// larger median (in a 640 x 480 view with f = 570 px a lateral offset is at most 0.56
/// of the depth, so the depth axis always has the larger median).
frames::RGBDFrame loadCloudFrame(const std::string& in, const std::string& axes, const geometry::Intrinsics& K) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  if (!fs::exists(in)) throw frames::FrameError(frames::FrameError::Kind::MissingFile, in, "file does not exist");
  // Read the untyped cloud first: PCL's typed conversion indexes
  // point 0 of an empty cloud (undefined behaviour in PCL 1.13).
  pcl::PCLPointCloud2 blob;
  if (pcl::io::loadPCDFile(in, blob) < 0)
    throw frames::FrameError(frames::FrameError::Kind::CorruptImage, in, "not a readable PCD file");
  if (static_cast<std::uint64_t>(blob.width) * blob.height == 0 || blob.data.empty())
    throw frames::FrameError(frames::FrameError::Kind::CorruptImage, in, "PCD file holds no points");
  pcl::fromPCLPointCloud2(blob, cloud);
  bool dataset_axes = axes == "dataset";
  if (axes == "auto") {
    std::vector<float> ys, zs;
    for (const auto& p : cloud)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) ys.push_back(p.y), zs.push_back(p.z);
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
    throw std::runtime_error(in + ": " + e.what() + " (read with --pcd-axes " + (dataset_axes ? "dataset" : "camera") +
                             "; the other convention is --pcd-axes " + (dataset_axes ? "camera" : "dataset") + ")");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Classify RGB-D frames or point clouds with a trained kdes recogniser"};
  app::setupApp(app);
  app.footer(
      "Examples:\n"
      "  kdes_predict --model model.h5 data/synthetic --subsample 4 --evaluate\n"
      "  kdes_predict --model model.h5 rgbd-dataset/apple/apple_1/apple_1_1_1_depthcrop.png --json\n"
      "  kdes_predict --model model.h5 object.pcd --pcd-axes camera\n"
      "Output: one line per input frame: <frame> <label> <score> (or JSON lines with --json).\n"
      "Exit codes: 0 ok, 1 usage, 2 input error (bad model, no input), 3 some inputs failed.");
  std::string model_path, descriptors, pcd_axes = "auto";
  std::vector<std::string> inputs;
  int threads = 0;
  bool json = false, evaluate = false;
  app::DatasetFlags ds_flags;
  app.add_option("--model", model_path, "recogniser saved by kdes_train --save-model")->required();
  app.add_option("INPUT", inputs, "dataset folders, frame files (any of a frame's files) or .pcd clouds")->required();
  ds_flags.add(app);
  app.add_option("--threads", threads, "threads (0 = all cores)");
  app.add_flag("--json", json, "JSON lines: frame, label, score, scores per class");
  app.add_flag("--evaluate", evaluate, "compare with the labels in the frames' names; print accuracy");
  app.add_option("--descriptors", descriptors, "fail unless the model uses exactly these descriptors");
  app.add_option("--pcd-axes", pcd_axes,
                 "camera: X right, Y down, Z forward; dataset: the RGB-D Object Dataset's PCDs (y forward, z up); "
                 "auto: the one whose depth axis (Z or y) has the larger median")
      ->check(CLI::IsMember({"auto", "camera", "dataset"}))->capture_default_str();
  if (int rc = app::parse(app, argc, argv); rc >= 0) return rc;
  auto err = [](const std::string& m) { std::cerr << "kdes_predict: " << m << "\n"; };
  if (threads > 0) omp_set_num_threads(threads);

  std::unique_ptr<pipeline::Recognizer> rec;
  try {
    rec = std::make_unique<pipeline::Recognizer>(pipeline::Recognizer::load(model_path));
  } catch (const std::exception& e) {
    err(e.what());
    return app::kInputError;
  }
  if (!descriptors.empty()) {
    try {
      const auto want = pipeline::parseDescriptorList(descriptors);
      if (want != rec->types()) {
        err(model_path + ": the model uses descriptors " + pipeline::joinDescriptorNames(rec->types()) +
            ", not the requested " + pipeline::joinDescriptorNames(want));
        return app::kInputError;
      }
    } catch (const std::exception& e) {
      err(e.what());
      return app::kUsage;
    }
  }

  std::vector<Item> items;
  auto addCloud = [&](const std::string& path) {
    const std::string stem = fs::path(path).stem().string();
    const geometry::Intrinsics K = rec->config().intrinsics;
    items.push_back({stem,
                     [path, pcd_axes, K, stem] {
                       frames::RGBDFrame f = loadCloudFrame(path, pcd_axes, K);
                       if (auto id = frames::parseFrameId(stem)) f.id = *id;
                       return f;
                     },
                     frames::parseFrameId(stem)});
  };
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      frames::Dataset ds;
      try {
        ds = ds_flags.select(in);
      } catch (const std::exception& e) {
        // A folder of .pcd clouds (no frame files) is read cloud by cloud.
        std::vector<std::string> clouds = pcdFiles(in);
        if (clouds.empty() || ds_flags.any()) {
          err(e.what());
          return app::kInputError;
        }
        for (const auto& c : clouds) addCloud(c);
        continue;
      }
      if (const std::string why = pipeline::missingColorReason(rec->types(), rec->config(), ds); !why.empty()) {
        err(model_path + " needs colour: " + in + ": " + why);
        return app::kInputError;
      }
      for (const auto& e : ds.entries()) {
        const frames::FramePaths p = e.paths;
        items.push_back({e.id.name(), [p] { return frames::loadFrame(p); }, e.id});
      }
    } else if (fs::path(in).extension() == ".pcd") {
      addCloud(in);
    } else {
      std::string stem;
      frames::FrameFileKind kind;
      bool full = false;
      const std::string file = fs::path(in).filename().string();
      if (!frames::splitFrameFileName(file, stem, kind, full) || !frames::parseFrameId(stem)) {
        err(in + ": not a dataset folder, a frame file (<category>_<instance>_<video>_<frame>_depthcrop.png, ...) or a .pcd");
        return app::kInputError;
      }
      const frames::FramePaths p = frames::FramePaths::forCrop(fs::path(in).parent_path().string(), stem);
      items.push_back({stem, [p] { return frames::loadFrame(p); }, frames::parseFrameId(stem)});
    }
  }

  std::vector<pipeline::Prediction> preds(items.size());
  std::vector<std::string> errors(items.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long i = 0; i < static_cast<long>(items.size()); ++i) {
    try {
      preds[i] = rec->predict(items[i].load());
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  }
  int failed = 0;
  std::vector<std::string> truth, predicted;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!errors[i].empty()) {
      std::cerr << "kdes_predict: skipped " << items[i].name << ": " << errors[i] << "\n";
      ++failed;
      continue;
    }
    const auto& p = preds[i];
    if (json) {
      nlohmann::json j{{"frame", items[i].name}, {"label", p.label}, {"score", p.score}};
      for (std::size_t k = 0; k < p.classes.size(); ++k) j["scores"][p.classes[k]] = p.scores[k];
      std::cout << j.dump() << "\n";
    } else {
      std::cout << items[i].name << " " << p.label << " " << std::fixed << std::setprecision(4) << p.score << "\n";
    }
    if (evaluate && items[i].id) {
      truth.push_back(rec->labelKind() == "instance" ? items[i].id->instanceName() : items[i].id->category);
      predicted.push_back(p.label);
    }
  }
  if (evaluate && static_cast<std::size_t>(failed) < items.size()) {
    if (truth.empty()) {
      err("--evaluate: no input frame has a parsable name to take its label from");
      return app::kInputError;
    }
    std::vector<std::string> classes = rec->classifier().classes();
    for (const auto& t : truth)
      if (std::find(classes.begin(), classes.end(), t) == classes.end()) classes.push_back(t);
    const eval::Confusion c = eval::confusion(classes, truth, predicted);
    const auto pc = c.perClassAccuracy();
    std::ostream& os = json ? std::cerr : std::cout;
    os << "accuracy (" << rec->labelKind() << "): " << std::fixed << std::setprecision(1) << 100 * c.accuracy()
       << " % of " << c.total() << " frames\n";
    for (std::size_t k = 0; k < classes.size(); ++k)
      if (std::isfinite(pc[k]))
        os << "  " << std::left << std::setw(24) << classes[k] << std::right << std::setw(6) << 100 * pc[k] << " %  ("
           << c.counts.row(static_cast<Eigen::Index>(k)).sum() << " frames"
           << (k >= rec->classifier().classes().size() ? ", a class the model does not know" : "") << ")\n";
  }
  if (failed) {
    std::cerr << "kdes_predict: " << failed << " of " << items.size() << " inputs failed\n";
    return static_cast<std::size_t>(failed) == items.size() ? app::kInputError : app::kPartialFailure;
  }
  return app::kOk;
}
