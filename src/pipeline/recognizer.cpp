#include "kdes/pipeline/recognizer.h"

#include <stdexcept>

namespace kdes::pipeline {

Recognizer::Recognizer(PipelineConfig config, std::vector<DescriptorType> types, Codebooks books,
                       ObjectClassifier classifier, std::string label_kind, nlohmann::json training)
    : config_(std::move(config)),
      types_(std::move(types)),
      extractor_(config_, types_, std::move(books)),
      classifier_(std::move(classifier)),
      label_kind_(std::move(label_kind)),
      training_(std::move(training)) {
  for (const auto& d : classifier_.descriptors()) {
    const DescriptorType t = parseDescriptorName(d);
    if (std::find(types_.begin(), types_.end(), t) == types_.end())
      throw std::invalid_argument("recogniser: the classifier uses " + d + ", which the descriptor set lacks");
  }
}

std::vector<Prediction> Recognizer::predictFeatures(const FeatureSet& X) const {
  const Eigen::MatrixXd S = classifier_.scores(X);
  std::vector<Prediction> out;
  for (Eigen::Index c = 0; c < S.cols(); ++c) {
    Prediction p;
    p.classes = classifier_.classes();
    p.scores.assign(S.col(c).data(), S.col(c).data() + S.rows());
    Eigen::Index best;
    p.score = S.col(c).maxCoeff(&best);
    p.label = p.classes[best];
    out.push_back(std::move(p));
  }
  return out;
}

Prediction Recognizer::predict(const frames::RGBDFrame& frame) const {
  FeatureSet X;
  for (const auto& [name, v] : extractor_(frame)) X[name] = v;
  return predictFeatures(X).front();
}

void Recognizer::save(const std::string& path) const {
  io::ModelArchive a;
  a.putString("bundle/kind", kKind);
  a.putString("bundle/descriptors", joinDescriptorNames(types_));
  a.putString("bundle/label", label_kind_);
  a.putJson("bundle/config", toJson(config_));
  a.putJson("bundle/training", training_);
  saveCodebooks(a, extractor_.codebooks());
  classifier_.save(a, "classifier");
  a.save(path);
}

Recognizer Recognizer::load(const std::string& path) {
  const io::ModelArchive a = io::ModelArchive::load(path);
  auto bad = [&](const std::string& why) {
    return io::ModelFileError(io::ModelFileError::Kind::WrongFormat, path, why);
  };
  if (!a.contains("bundle/kind") || a.getString("bundle/kind") != kKind)
    throw bad("a kdes archive but not a trained recogniser (bundle/kind is not kdes-recognizer)");
  PipelineConfig config;
  std::vector<DescriptorType> types;
  try {
    config = configFromJson(a.getJson("bundle/config"));
    types = parseDescriptorList(a.getString("bundle/descriptors"));
  } catch (const std::invalid_argument& e) {
    throw io::ModelFileError(io::ModelFileError::Kind::BadContent, path, e.what());
  }
  Codebooks books = loadCodebooks(a, types, config);
  ObjectClassifier clf = ObjectClassifier::load(a, "classifier");
  const std::string label = a.getString("bundle/label");
  if (label != "category" && label != "instance") throw bad("bundle/label must be category or instance");
  try {
    return Recognizer(std::move(config), std::move(types), std::move(books), std::move(clf), label,
                      a.getJson("bundle/training"));
  } catch (const std::invalid_argument& e) {
    throw io::ModelFileError(io::ModelFileError::Kind::BadContent, path, e.what());
  }
}

}  // namespace kdes::pipeline
