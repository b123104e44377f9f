#pragma once
// What kdes_train does with a feature store, as library calls (C++ and Python users get the
// numbers and the model file the CLI gives): open the store of a kdes_extract run and read
// only the chosen descriptors, make the classifier settings (the store's power transform,
// the block weights), evaluate under a protocol, and train and save a recogniser on every
// frame.
//
//   eval::StoreTrainingOptions o;
//   o.features = "out/features";
//   o.protocol = "category";
//   eval::StoreTraining run = eval::openStoreTraining(o);
//   const eval::EvaluationReport rep = eval::evaluateStore(run);   // kdes_train --protocol
//   eval::writeMetricsJson(rep, "metrics.json");                  // --json
//   if (!run.model_path.empty()) eval::trainStoreModel(run);        // --save-model
//
// Messages name the options as kdes_train's flags do ("--block-weights: ...").
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kdes/eval/evaluation.h"
#include "kdes/eval/option_error.h"
#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/recognizer.h"

namespace kdes::eval {

/// \brief What a kdes_train run does (its options, as fields).
struct StoreTrainingOptions {
  std::string features;  ///< kdes_extract's output folder, or its features.h5
  /// \brief Names or groups, comma-separated (pipeline::parseDescriptorList); empty: every
  /// descriptor of the store. Used in the canonical order (depth descriptors first).
  std::string descriptors;
  std::string protocol;  ///< a Protocol name or "greedy"; empty: no evaluation
  /// \brief "category" or "instance": what a model predicts and greedy's base; empty: the
  /// protocol's label (category without a protocol, and for greedy).
  std::string label;
  bool combine = false;    ///< also the concatenation of the chosen descriptors
  int trials = 10;         ///< splits of instance-acf / category / category-subsampled
  int max_categories = 0;  ///< category-subsampled: largest number of categories (0 = all)
  int only_split = 0;      ///< 1-based: only this split (EvaluationOptions::only_split)
  bool train_cv = false;   ///< EvaluationOptions::train_cv
  std::uint64_t seed = 1;  ///< the splits' and the SVMs' seed
  int threads = 0;         ///< 0 = all cores
  /// \brief Classifier settings: block_normalization, combination, linear.implementation, ...; the run sets its seed,
  /// threads, power (the store's) and block weights.
  pipeline::ClassifierParams classifier;
  /// \brief Block weights: "NAME=W,..." (after the block normalisation; unlisted blocks 1), "auto" (chosen by
  /// cross-validation on the training frames) or empty (1 each).
  std::string block_weights;
  std::string
      block_weight_grid;  ///< with "auto": the candidates, "0.5,1,2"; empty: the classifier's
  /// \brief Late fusion: the candidate weights of each descriptor chosen on the training frames,
  /// "0,0.5,1,2" (values >= 0, one > 0; "1": equal weights); empty: the classifier's (0, 0.5, 1, 2).
  std::string fusion_weight_grid;
  /// \brief Where trainStoreModel saves the recogniser; empty: nowhere with a protocol (no model is
  /// trained), <features folder>/model.h5 without one.
  std::string model_path;
  /// \brief The memory budget (--memory-limit; eval/memory_budget.h): "512M", "4G", bytes, or
  /// "auto"/empty (80 % of the available memory). When the in-memory path's estimate
  /// exceeds it, the run trains and scores out of core, from the store in row blocks.
  std::string memory_limit;
  std::function<void(const std::string&)> log;  ///< evaluation progress
  std::function<void(const std::string&)>
      notice;  ///< what a model's training chose (weights, combination)
};

/// \brief A store opened for training: what openStoreTraining read and settled.
struct StoreTraining {
  StoreTrainingOptions options;
  std::string store_path;                 ///< features.h5
  std::string codebooks_path;             ///< codebooks.h5 beside it
  std::vector<std::string> descriptors;   ///< the chosen ones, canonical order
  pipeline::FeatureStore store;           ///< with only the chosen descriptors' matrices (in memory)
  pipeline::ClassifierParams classifier;  ///< as evaluateStore and trainStoreModel use it
  std::string model_path;                 ///< where trainStoreModel saves ("" : no model)
  std::uint64_t memory_budget = 0;        ///< the budget in bytes (given or auto)
  std::uint64_t in_memory_bytes = 0;      ///< what the in-memory path needs (estimate)
  /// \brief Out of core: the open store file (its descriptors verified), store rows per
  /// block and the blocks; `store` then holds the frames only. Null: in memory.
  std::shared_ptr<const pipeline::FeatureStoreReader> blocks_from;
  long block_rows = 0;
  std::size_t row_blocks = 0;
  /// \brief Which path, for the user: "training in memory (1.2 GiB of a 19 GiB budget)" or
  /// "training out of core: 37 row blocks of 1,000 rows (budget 512 MiB; in memory: 4.1 GiB)".
  std::string training_path;
};

/// \brief Opens the store (archive, frames, failures and configuration checked before the options
/// are checked against it), estimates the in-memory path's memory (memory_budget.h) and,
/// when it fits options.memory_limit, reads only the chosen descriptors' matrices; otherwise
/// plans the out-of-core path (row blocks sized to the budget) and verifies the chosen
/// descriptors' checksums in a streamed pass.
/// \param options the run's options; `features` names the store.
/// \return the opened run.
/// \throws OptionError for a malformed descriptor list or block weights (or block weight grid).
/// \throws std::exception (naming the
/// file) for a missing or unreadable store, a descriptor it lacks, or no configuration;
/// std::invalid_argument when out of core is needed but the budget is too small for one row
/// block (naming the minimum) or a method has no fixed design (covariance, automatic block
/// weights, late fusion); OptionError for a malformed --memory-limit.
StoreTraining openStoreTraining(const StoreTrainingOptions& options);
/// \brief The same from a store already in memory (it must hold the chosen descriptors; the others
/// are dropped).
/// \param store the store, moved in.
/// \param store_path names it in messages and the model's record (codebooks.h5 and
/// model.h5 are looked for / put beside it).
/// \param options the run's options.
/// \throws OptionError and std::exception as openStoreTraining().
StoreTraining storeTraining(pipeline::FeatureStore store, const std::string& store_path,
                            const StoreTrainingOptions& options);

/// \brief Trains and tests under options.protocol (eval::evaluate).
///
/// When no model is to be
/// trained afterwards (run.model_path empty) the store's features are consumed
/// (evaluate(FeatureStore&&): the same numbers in half the memory).
/// \throws std::invalid_argument as evaluate() (and parseLabelKind() for a bad label).
EvaluationReport evaluateStore(StoreTraining& run);

/// \brief What trainStoreModel() trained.
struct TrainedModel {
  /// \brief The trained recogniser.
  pipeline::Recognizer recognizer;
  std::string label;       ///< "category" or "instance"
  std::size_t frames = 0;  ///< training frames
  std::string path;        ///< where it was saved ("" : not saved)
};
/// \brief A recogniser on every frame (eval::trainRecognizer; the store's features are moved out),
/// saved to run.model_path when that is set.
///
/// Its training record holds the store's
/// absolute path, the kdes version and the protocol it was evaluated with.
/// \throws std::invalid_argument as trainRecognizer() (and for a bad label or protocol
/// name); what trainRecognizer() and the recogniser's save throw.
TrainedModel trainStoreModel(StoreTraining& run);

/// \brief The metrics JSON kdes_train --json writes (toJson, two-space indent), written atomically.
/// \throws std::runtime_error naming `path` when it cannot be written (io::writeFileAtomically).
void writeMetricsJson(const EvaluationReport& report, const std::string& path);

}  // namespace kdes::eval
