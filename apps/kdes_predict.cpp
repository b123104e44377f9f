// kdes_predict: classify frames (a dataset folder, single frames, or .pcd clouds) with a
// recogniser trained by kdes_train.
#include <omp.h>

#include <iomanip>

#include "app_common.h"
#include "kdes/eval/batch_prediction.h"
#include "kdes/pipeline/recognizer.h"

using namespace kdes;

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
  if (threads > 0) omp_set_num_threads(threads);

  return app::exitCodeOf("kdes_predict", [&] {
    const pipeline::Recognizer rec = pipeline::Recognizer::load(model_path);
    if (!descriptors.empty()) eval::requireDescriptors(rec, descriptors, model_path);
    eval::PredictionInputOptions po;
    po.filter = ds_flags.filter;
    po.pcd_axes = pcd_axes;
    po.model_name = model_path;
    const std::vector<eval::PredictionInput> items = eval::predictionInputs(inputs, rec, po);
    if (const std::string notice = eval::cloudScoreNotice(rec, items, model_path); !notice.empty())
      std::cerr << "kdes_predict: notice: " << notice << "\n";
    const std::vector<eval::PredictionOutcome> outcomes = eval::predictInputs(rec, items);
    int failed = 0;
    for (const auto& o : outcomes) {
      if (o.failed) {
        std::cerr << "kdes_predict: skipped " << o.name << ": " << o.error << "\n";
        ++failed;
      } else if (json) {
        std::cout << eval::predictionJson(o).dump() << "\n";
      } else {
        std::cout << o.name << " " << o.prediction.label << " " << std::fixed << std::setprecision(4) << o.prediction.score
                  << "\n";
      }
    }
    if (evaluate && static_cast<std::size_t>(failed) < outcomes.size())
      (json ? std::cerr : std::cout) << eval::accuracySummary(eval::predictionAccuracy(rec, outcomes));
    if (failed) {
      std::cerr << "kdes_predict: " << failed << " of " << outcomes.size() << " inputs failed\n";
      return static_cast<std::size_t>(failed) == outcomes.size() ? app::kInputError : app::kPartialFailure;
    }
    return app::kOk;
  });
}
