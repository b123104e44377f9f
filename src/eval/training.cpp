#include "kdes/eval/training.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "kdes/io/model_archive.h"
#include "kdes/pipeline/config.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/store_design_blocks.h"

namespace kdes::eval {
namespace {

// The recogniser of a trained classifier: the codebooks of its descriptors and the record.
pipeline::Recognizer assemble(std::size_t frames, const pipeline::PipelineConfig& config,
                              const std::vector<std::string>& used, pipeline::ObjectClassifier clf,
                              const pipeline::ClassifierParams& cp, const std::string& codebooks_path,
                              const TrainOptions& options) {
  const std::string label = labelKindName(options.label);
  std::vector<pipeline::DescriptorType> types;
  for (const auto& d : used) types.push_back(pipeline::parseDescriptorName(d));
  const io::ModelArchive books_archive = io::ModelArchive::load(codebooks_path);
  pipeline::Codebooks books = pipeline::loadCodebooks(books_archive, types, config);

  nlohmann::json training = options.record.is_object() ? options.record : nlohmann::json::object();
  training["frames"] = frames;
  training["label"] = label;
  training["descriptors"] = used;
  training["block_normalization"] = cp.block_normalization;
  training["block_weights"] = clf.blockWeights();
  training["auto_block_weights"] = cp.auto_block_weights;
  training["combination"] = used.size() > 1 && cp.combination == "late-fusion" && !cp.auto_block_weights &&
                                    cp.block_weights.empty()
                                ? "late-fusion"
                                : "concatenation";
  training["seed"] = cp.seed;
  training["classes"] = clf.classes();
  return pipeline::Recognizer(config, std::move(types), std::move(books), std::move(clf), label, std::move(training));
}

}  // namespace

pipeline::Recognizer trainRecognizer(pipeline::FeatureStore& store, const std::string& codebooks_path,
                                     const TrainOptions& options) {
  if (store.size() == 0) throw std::invalid_argument("the feature store holds no frame to train on");
  if (!store.config.contains("config")) throw std::invalid_argument("the feature store records no configuration");
  const pipeline::PipelineConfig config = pipeline::configFromJson(store.config.at("config"));

  std::vector<std::string> used = options.descriptors;
  if (used.empty())
    for (const auto& [name, m] : store.features) used.push_back(name);
  used = pipeline::canonicalDescriptorNames(used);
  for (const auto& d : used)
    if (!store.features.count(d)) throw std::invalid_argument("the feature store has no " + d + " features");

  std::vector<std::string> y;
  y.reserve(store.size());
  for (const auto& f : store.frames) y.push_back(labelOf(f, options.label));
  // Folds of the classifier's own choices (late fusion, automatic block weights): by
  // instance for category labels, by video for instance labels.
  const std::vector<int> groups = validationGroups(store.frames, options.label);

  pipeline::ClassifierParams cp = options.classifier;
  cp.power = config.power;
  // The chosen matrices are the training set (moved, not copied).
  pipeline::FeatureSet X;
  for (const auto& d : used) X[d] = std::move(store.features.at(d));
  for (const auto& d : used) store.features.erase(d);
  pipeline::ObjectClassifier clf(cp);
  clf.fit(X, used, y, groups);
  X.clear();
  if (used.size() > 1 && options.log)
    options.log(std::string(!clf.notes().empty() && clf.notes().back().rfind("late fusion", 0) == 0 ? clf.notes().back() + "\n" : "") +
                "block weights of the model: " +
                pipeline::formatBlockWeights(clf.blockWeights()) +
                (cp.auto_block_weights ? " (chosen by cross-validation on the training frames)" : ""));

  return assemble(store.size(), config, used, std::move(clf), cp, codebooks_path, options);
}

pipeline::Recognizer trainRecognizerBlocks(const pipeline::FeatureStoreReader& reader, long block_rows,
                                           const std::string& codebooks_path, const TrainOptions& options) {
  const pipeline::FeatureStore& meta = reader.metadata();
  if (meta.size() == 0) throw std::invalid_argument("the feature store holds no frame to train on");
  if (!meta.config.contains("config")) throw std::invalid_argument("the feature store records no configuration");
  const pipeline::PipelineConfig config = pipeline::configFromJson(meta.config.at("config"));
  std::vector<std::string> used = options.descriptors;
  if (used.empty()) used = reader.descriptors();
  used = pipeline::canonicalDescriptorNames(used);
  for (const auto& d : used)
    if (std::find(reader.descriptors().begin(), reader.descriptors().end(), d) == reader.descriptors().end())
      throw std::invalid_argument("the feature store has no " + d + " features");
  std::vector<std::string> y;
  y.reserve(meta.size());
  for (const auto& f : meta.frames) y.push_back(labelOf(f, options.label));
  pipeline::ClassifierParams cp = options.classifier;
  cp.power = config.power;
  pipeline::ObjectClassifier clf(cp);
  if (!clf.fixedDesign(used))
    throw std::invalid_argument("out of core: the model's design matrix is not fixed (a covariance block, automatic "
                                "block weights or late fusion need the features in memory)");
  clf.prepareDesign(used);
  std::vector<int> rows(meta.size());
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<int>(i);
  {
    pipeline::StoreDesignBlocks blocks(reader, clf, rows, block_rows);
    clf.fitBlocks(blocks, used, y);
  }
  if (used.size() > 1 && options.log)
    options.log("block weights of the model: " + pipeline::formatBlockWeights(clf.blockWeights()));
  return assemble(meta.size(), config, used, std::move(clf), cp, codebooks_path, options);
}

}  // namespace kdes::eval
