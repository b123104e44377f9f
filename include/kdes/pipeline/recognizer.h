#pragma once
// A trained recogniser: the descriptor set and all its parameters, the codebooks, the
// classifier, the class names and how it was trained, in one model file (a kdes
// archive; docs/model_file.md). predict() turns a frame into a label and per-class scores.
#include <string>
#include <vector>

#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/extractor.h"

namespace kdes::pipeline {

/// \brief The recogniser's answer for one frame.
struct Prediction {
  std::string label;                ///< the class of the largest score
  double score = 0;                 ///< the winning class's score
  std::vector<std::string> classes;
  std::vector<double> scores;       ///< per class, same order
};

/// \brief A trained recogniser: configuration, codebooks and classifier, saved as one file.
/// Const members may be called from several threads at once.
class Recognizer {
 public:
  static constexpr const char* kKind = "kdes-recognizer";

  /// \brief Assembles a recogniser from trained parts.
  /// \param label_kind  "category" or "instance".
  /// \param training    how it was trained (free-form JSON, stored in the model file).
  /// \throws std::invalid_argument when the classifier uses a descriptor not in `types`.
  Recognizer(PipelineConfig config, std::vector<DescriptorType> types, Codebooks books, ObjectClassifier classifier,
             std::string label_kind, nlohmann::json training);

  const PipelineConfig& config() const { return config_; }
  const std::vector<DescriptorType>& types() const { return types_; }
  const std::string& labelKind() const { return label_kind_; }  ///< "category" or "instance"
  const nlohmann::json& training() const { return training_; }
  const ObjectClassifier& classifier() const { return classifier_; }
  const FeatureExtractor& extractor() const { return extractor_; }

  /// \brief Describes one frame and classifies it.
  /// \throws like FeatureExtractor when the frame cannot be described.
  Prediction predict(const frames::RGBDFrame& frame) const;
  /// \brief Classifies features computed elsewhere (FeatureExtractor's output, one column
  /// per frame for every descriptor the classifier uses); one Prediction per column.
  std::vector<Prediction> predictFeatures(const FeatureSet& X) const;

  /// \brief Writes the model file (atomic). \throws io::ModelFileError(Io) naming the file.
  void save(const std::string& path) const;
  /// \brief Reads a model file written by save().
  /// \throws io::ModelFileError naming the file when it is not a kdes archive, not a
  ///         recogniser, or its parts do not agree.
  static Recognizer load(const std::string& path);

 private:
  PipelineConfig config_;
  std::vector<DescriptorType> types_;
  FeatureExtractor extractor_;
  ObjectClassifier classifier_;
  std::string label_kind_;
  nlohmann::json training_;
};

}  // namespace kdes::pipeline
