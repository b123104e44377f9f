#include "kdes/eval/batch_prediction.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "kdes/eval/frame_selection.h"
#include "kdes/eval/pcd_frame.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/extractor.h"

namespace fs = std::filesystem;

namespace kdes::eval {

std::vector<PredictionInput> predictionInputs(const std::vector<std::string>& paths,
                                              const pipeline::Recognizer& rec,
                                              const PredictionInputOptions& options) {
  std::vector<PredictionInput> items;
  auto addCloud = [&](const std::string& path) {
    const std::string stem = fs::path(path).stem().string();
    const geometry::Intrinsics K = rec.config().intrinsics;
    items.push_back({stem,
                     [path, axes = options.pcd_axes, K, stem] {
                       frames::RGBDFrame f = loadPcdFrame(path, axes, K);
                       if (auto id = frames::parseFrameId(stem)) f.id = *id;
                       return f;
                     },
                     frames::parseFrameId(stem), true});
  };
  for (const auto& in : paths) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      frames::Dataset ds;
      try {
        ds = selectFrames(in, options.filter);
      } catch (const std::exception&) {
        // A folder of .pcd clouds (no frame files) is read cloud by cloud.
        const std::vector<std::string> clouds = pcdFilesUnder(in);
        if (clouds.empty() || restrictsFrames(options.filter)) throw;
        for (const auto& c : clouds) addCloud(c);
        continue;
      }
      if (const std::string why = pipeline::missingColorReason(rec.types(), rec.config(), ds);
          !why.empty())
        throw std::runtime_error(options.model_name + " needs colour: " + in + ": " + why);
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
      if (!frames::splitFrameFileName(file, stem, kind, full) || !frames::parseFrameId(stem))
        throw std::runtime_error(
            in +
            ": not a dataset folder, a frame file "
            "(<category>_<instance>_<video>_<frame>_depthcrop.png, ...) or a .pcd");
      const frames::FramePaths p = frames::FramePaths::forCrop(fs::path(in).parent_path().string(), stem);
      items.push_back({stem, [p] { return frames::loadFrame(p); }, frames::parseFrameId(stem)});
    }
  }
  return items;
}

std::string cloudScoreNotice(const pipeline::Recognizer& rec, const std::vector<PredictionInput>& inputs,
                             const std::string& model_name) {
  const auto clouds = std::count_if(inputs.begin(), inputs.end(), [](const PredictionInput& i) { return i.cloud; });
  if (clouds == 0 || rec.config().object_only.enabled) return "";
  return model_name + " describes whole crops, background included (the default), and " +
         (clouds == 1 ? std::string("the .pcd input holds") : std::to_string(clouds) + " .pcd inputs hold") +
         " the object's points only: " + (clouds == 1 ? "its scores are" : "their scores are") +
         " not comparable with those of the PNG frames of the same view (lower, even when the label is "
         "right). For comparable scores, train a model that describes the object only: "
         "kdes_extract DATASET -o FEATURES --object-only (config key object_only.enabled), then kdes_train "
         "FEATURES --save-model MODEL";
}

void requireDescriptors(const pipeline::Recognizer& rec, const std::string& list,
                        const std::string& model_name) {
  std::vector<pipeline::DescriptorType> want;
  try {
    want = pipeline::parseDescriptorList(list);
  } catch (const std::exception& e) {
    throw OptionError(e.what());
  }
  if (want != rec.types())
    throw std::runtime_error(model_name + ": the model uses descriptors " +
                             pipeline::joinDescriptorNames(rec.types()) + ", not the requested " +
                             pipeline::joinDescriptorNames(want));
}

std::vector<PredictionOutcome> predictInputs(const pipeline::Recognizer& rec,
                                             const std::vector<PredictionInput>& inputs) {
  std::vector<PredictionOutcome> out(inputs.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long i = 0; i < static_cast<long>(inputs.size()); ++i) {
    PredictionOutcome& o = out[static_cast<std::size_t>(i)];
    o.name = inputs[static_cast<std::size_t>(i)].name;
    o.id = inputs[static_cast<std::size_t>(i)].id;
    try {
      o.prediction = rec.predict(inputs[static_cast<std::size_t>(i)].load());
    } catch (const std::exception& e) {
      o.failed = true;
      o.error = e.what();
    }
  }
  return out;
}

nlohmann::json predictionJson(const PredictionOutcome& outcome) {
  const pipeline::Prediction& p = outcome.prediction;
  nlohmann::json j{{"frame", outcome.name}, {"label", p.label}, {"score", p.score}};
  for (std::size_t k = 0; k < p.classes.size(); ++k) j["scores"][p.classes[k]] = p.scores[k];
  return j;
}

PredictionAccuracy predictionAccuracy(const pipeline::Recognizer& rec,
                                      const std::vector<PredictionOutcome>& outcomes) {
  std::vector<std::string> truth, predicted;
  for (const auto& o : outcomes)
    if (!o.failed && o.id) {
      truth.push_back(rec.labelKind() == "instance" ? o.id->instanceName() : o.id->category);
      predicted.push_back(o.prediction.label);
    }
  if (truth.empty())
    throw std::invalid_argument(
        "--evaluate: no input frame has a parsable name to take its label from");
  std::vector<std::string> classes = rec.classifier().classes();
  const std::size_t known = classes.size();
  for (const auto& t : truth)
    if (std::find(classes.begin(), classes.end(), t) == classes.end()) classes.push_back(t);
  return {rec.labelKind(), confusion(classes, truth, predicted), known};
}

std::string accuracySummary(const PredictionAccuracy& a) {
  const Confusion& c = a.confusion;
  const auto pc = c.perClassAccuracy();
  std::ostringstream os;
  os << "accuracy (" << a.label_kind << "): " << std::fixed << std::setprecision(1)
     << 100 * c.accuracy() << " % of " << c.total() << " frames\n";
  for (std::size_t k = 0; k < c.classes.size(); ++k)
    if (std::isfinite(pc[k]))
      os << "  " << std::left << std::setw(24) << c.classes[k] << std::right << std::setw(6)
         << 100 * pc[k] << " %  (" << c.counts.row(static_cast<Eigen::Index>(k)).sum() << " frames"
         << (k >= a.model_classes ? ", a class the model does not know" : "") << ")\n";
  return os.str();
}

}  // namespace kdes::eval
