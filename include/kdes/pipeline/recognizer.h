#pragma once
// A trained recogniser: the descriptor set and all its parameters, the codebooks, the
// classifier, the class names and how it was trained, in one model file (a kdes
// archive; docs/model_file.md). predict() turns a frame into a label and per-class scores.
#include <string>
#include <vector>

#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/extractor.h"

namespace kdes::pipeline {

struct Prediction {
  std::string label;
  double score = 0;                 ///< the winning class's score
  std::vector<std::string> classes;
  std::vector<double> scores;       ///< per class, same order
};

class Recognizer {
 public:
  static constexpr const char* kKind = "kdes-recognizer";

  Recognizer(PipelineConfig config, std::vector<DescriptorType> types, Codebooks books, ObjectClassifier classifier,
             std::string label_kind, nlohmann::json training);

  const PipelineConfig& config() const { return config_; }
  const std::vector<DescriptorType>& types() const { return types_; }
  const std::string& labelKind() const { return label_kind_; }  ///< "category" or "instance"
  const nlohmann::json& training() const { return training_; }
  const ObjectClassifier& classifier() const { return classifier_; }
  const FeatureExtractor& extractor() const { return extractor_; }

  /// Throws like FeatureExtractor when the frame cannot be described.
  Prediction predict(const frames::RGBDFrame& frame) const;
  /// For features computed elsewhere (one column each).
  std::vector<Prediction> predictFeatures(const FeatureSet& X) const;

  void save(const std::string& path) const;
  /// Validates the file (io::ModelArchive) and that it is a recogniser whose parts agree.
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
