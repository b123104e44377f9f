#pragma once
// Training a recogniser on every frame of a feature store: what `kdes_train --save-model`
// does, as a library call (C++ and Python users get the same model as the CLI).
//
// The chosen descriptors' matrices are moved out of the store into one ObjectClassifier
// (one descriptor, or the combination of all chosen ones with the classifier's block
// normalisation and weights); the codebooks the store was extracted with are loaded from
// codebooks.h5 beside it; the result carries the pipeline configuration the store records.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kdes/eval/protocols.h"
#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/recognizer.h"

namespace kdes::eval {

/// \brief What trainRecognizer() trains.
struct TrainOptions {
  LabelKind label = LabelKind::Category;  ///< what the recogniser predicts
  /// \brief Descriptors to train on (names); empty: every descriptor of the store. Used in the
  /// canonical order (pipeline::canonicalDescriptorNames) whatever the order given.
  std::vector<std::string> descriptors;
  pipeline::ClassifierParams classifier;  ///< power is taken from the store's configuration
  /// \brief Extra fields for the model's training record (e.g. kdes_version, evaluated_with).
  nlohmann::json record = nlohmann::json::object();
  std::function<void(const std::string&)> log;  ///< notices (the weights chosen, ...)
};

/// \brief Trains on every frame of `store` (its features are moved out: the store keeps its
/// frames and configuration).
/// \param store the feature store; its features are empty afterwards.
/// \param codebooks_path the codebooks.h5 written with the store.
/// \param options label, descriptors, classifier settings, record, log.
/// \return the recogniser.
/// \throws std::invalid_argument when the store holds no frame, lacks a chosen descriptor
/// or records no configuration.
/// \throws io::ModelFileError and whatever else ModelArchive::load / loadCodebooks throw for
/// bad codebooks.
pipeline::Recognizer trainRecognizer(pipeline::FeatureStore& store, const std::string& codebooks_path,
                                     const TrainOptions& options);

/// \brief The same recogniser trained out of core: from the store FILE in blocks of
/// `block_rows` store rows (pipeline::StoreDesignBlocks, LinearSVM::fitBlocks; the model
/// records the implementation "out-of-core"). Only for a fixed design (no covariance block,
/// automatic block weights or late fusion). The reader's descriptors should have been
/// verified (FeatureStoreReader::verify).
/// \throws std::invalid_argument as trainRecognizer(), for a design that is not fixed, or
///         block_rows < 1.
pipeline::Recognizer trainRecognizerBlocks(const pipeline::FeatureStoreReader& reader, long block_rows,
                                           const std::string& codebooks_path, const TrainOptions& options);

}  // namespace kdes::eval
