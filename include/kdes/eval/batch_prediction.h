#pragma once
// Recognising many inputs with a trained recogniser (what kdes_predict does): dataset
// folders (filtered), single frame files, .pcd clouds and folders of them; every input
// predicted in parallel, an input that fails recorded with its reason (not fatal); the
// accuracy against the labels in the frames' names (kdes_predict --evaluate).
//
//   const auto inputs = eval::predictionInputs({"data/synthetic"}, rec, {});
//   const auto outcomes = eval::predictInputs(rec, inputs);
//   std::cout << eval::accuracySummary(eval::predictionAccuracy(rec, outcomes));
//
// Messages name the options as kdes_predict's flags do ("--pcd-axes dataset").
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kdes/eval/metrics.h"
#include "kdes/eval/option_error.h"
#include "kdes/frames/dataset.h"
#include "kdes/frames/frame_id.h"
#include "kdes/pipeline/recognizer.h"

namespace kdes::eval {

/// \brief One input to recognise: its name, how to load it, and its label when the name parses.
struct PredictionInput {
  std::string name;                     ///< the frame's id, or the .pcd file's stem
  std::function<frames::RGBDFrame()> load;  ///< reads the frame (throws when it cannot)
  std::optional<frames::FrameId> id;  ///< parsed from the name: the label --evaluate compares with
  bool cloud = false;                 ///< a .pcd cloud (the object's points only)
};

/// \brief How predictionInputs() selects and reads its inputs.
struct PredictionInputOptions {
  frames::DatasetFilter filter;       ///< applied to dataset folders (not to files named one by one)
  std::string pcd_axes = "auto";  ///< "auto", "camera" or "dataset" (loadPcdFrame)
  std::string model_name = "the model";  ///< names the recogniser in messages (its file)
};

/// \brief The inputs, in the order given (nothing is loaded yet).
///
/// A folder gives its selected frames in dataset order, or,
/// when it holds no frame files and no filter restricts it, its .pcd clouds in natural
/// order.
/// \param paths dataset folders, frame files, .pcd files or folders of them.
/// \param rec the recogniser (its descriptors and intrinsics).
/// \param options filter, PCD axes and the model's name in messages.
/// \return one input per frame or cloud.
/// \throws std::runtime_error (frames::FrameError for a missing folder) when a folder
/// selects nothing, when a folder lacks the colour images the model's descriptors need, or
/// when a path is neither a folder, a frame file nor a .pcd.
std::vector<PredictionInput> predictionInputs(const std::vector<std::string>& paths,
                                              const pipeline::Recognizer& rec,
                                              const PredictionInputOptions& options);

/// \brief The notice kdes_predict prints when `inputs` hold .pcd clouds and the recogniser
/// describes whole crops (its configuration's object_only is off): a dataset .pcd holds the
/// object's points only, without the background the training crops had, so its scores are
/// not comparable with those of the PNG frames of the same view; it says how to train an
/// object-only model. Empty when no input is a cloud or the model describes the object only.
/// \param rec the recogniser.
/// \param inputs what predictionInputs() returned.
/// \param model_name names the recogniser in the notice.
std::string cloudScoreNotice(const pipeline::Recognizer& rec, const std::vector<PredictionInput>& inputs,
                             const std::string& model_name);

/// \brief Checks that the recogniser uses exactly the descriptors of `list` (kdes_predict --descriptors).
/// \param rec the recogniser.
/// \param list comma-separated descriptor names or groups.
/// \param model_name names the recogniser in messages.
/// \throws OptionError for a malformed list.
/// \throws std::runtime_error when the
/// recogniser does not use exactly the descriptors of `list` (kdes_predict --descriptors).
void requireDescriptors(const pipeline::Recognizer& rec, const std::string& list,
                        const std::string& model_name);

/// \brief The result of recognising one input.
struct PredictionOutcome {
  /// \brief The input's name (PredictionInput::name).
  std::string name;
  /// \brief The input's label, when its name parses.
  std::optional<frames::FrameId> id;
  /// \brief True when loading or recognising threw.
  bool failed = false;
  std::string error;                ///< why, when failed
  pipeline::Prediction prediction;  ///< when not failed
};

/// \brief Loads and recognises every input, in parallel (OpenMP; outcomes in input order).
///
/// An input that fails is recorded (failed, error = what()), never thrown.
std::vector<PredictionOutcome> predictInputs(const pipeline::Recognizer& rec,
                                             const std::vector<PredictionInput>& inputs);

/// \brief One JSON line of kdes_predict --json: frame, label, score, scores per class.
nlohmann::json predictionJson(const PredictionOutcome& outcome);

/// \brief Accuracy of predicted inputs against the labels in their names.
struct PredictionAccuracy {
  std::string label_kind;  ///< "category" or "instance"
  Confusion confusion;     ///< the model's classes first, then the unknown true labels
  /// \brief Number of the model's classes (the first rows / columns of `confusion`).
  std::size_t model_classes = 0;
};
/// \brief The confusion of the successful outcomes whose name parses, against the recogniser's
/// label kind.
/// \throws std::invalid_argument when no such outcome exists.
PredictionAccuracy predictionAccuracy(const pipeline::Recognizer& rec,
                                      const std::vector<PredictionOutcome>& outcomes);
/// \brief What kdes_predict --evaluate prints: the accuracy, then per class with frames.
std::string accuracySummary(const PredictionAccuracy& accuracy);

}  // namespace kdes::eval
