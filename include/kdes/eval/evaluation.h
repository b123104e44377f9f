#pragma once
// Training and testing classifiers on a feature store under one of the papers'
// protocols, for each descriptor alone and for their combination, and the reports
// (metrics JSON, a Markdown report laid out like the papers' tables, PNG plots).
//
// greedy: forward selection of descriptors (depth KDES paper, Fig. 10): start from
// nothing; at each step add the descriptor whose addition gives the best mean accuracy
// of the combination under the base protocol (instance-lso for --label instance,
// category otherwise); report the curve.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kdes/eval/metrics.h"
#include "kdes/eval/protocols.h"
#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/feature_store.h"

namespace kdes::eval {

/// \brief What evaluate() runs: protocol, descriptors, classifier and reporting options.
struct EvaluationOptions {
  std::string protocol = "instance-lso";  ///< a Protocol name, or "greedy"
  LabelKind label = LabelKind::Instance;  ///< greedy's base; otherwise implied by the protocol
  /// \brief Trials, seed and category limit of the protocol.
  ProtocolOptions splits;
  std::vector<std::string> descriptors;   ///< empty: every descriptor in the store
  bool combine = false;                   ///< also the concatenation of all chosen descriptors
  /// \brief Classifier settings of every method.
  pipeline::ClassifierParams classifier;
  /// \brief Also score every method by cross-validation on each split's TRAINING frames only
  /// (folds by video: train on the other videos, validate on one; e.g. instance-lso:
  /// video 1 -> 4 and 4 -> 1): the criterion for choosing settings without the test set.
  bool train_cv = false;
  /// \brief 1-based: evaluate only this split of the protocol's list (kdes_train --only-trial;
  /// the splits are the same pure functions of the frames and the seed, so trial I alone
  /// gives the numbers a full run gives for it). 0: every split. Not for greedy.
  int only_split = 0;
  /// \brief Progress messages (none when empty).
  std::function<void(const std::string&)> log;
  /// \brief Out of core: when set, every method trains and scores from this store FILE in
  /// blocks of `block_rows` store rows (pipeline::StoreDesignBlocks; the linear SVM by
  /// LinearSVM::fitBlocks), and the store passed to evaluate() needs only its frames (no
  /// features). Every method must have a fixed design (ObjectClassifier::fixedDesign: no
  /// covariance block, no automatic block weights, no late fusion). The reader must
  /// outlive the call; its descriptors should have been verified (FeatureStoreReader::verify).
  const pipeline::FeatureStoreReader* blocks_from = nullptr;
  long block_rows = 0;  ///< with blocks_from: store rows per block, >= 1
};

/// \brief The results of one method (one descriptor, or the combination) over the splits.
struct MethodResult {
  std::string name;                      ///< "depth-gradient" or "combined(a+b+...)"
  /// \brief The descriptors the method uses.
  std::vector<std::string> descriptors;
  std::vector<double> accuracy;          ///< per split, in [0, 1]
  /// \brief Mean +- sd of `accuracy`.
  MeanSd summary;
  Confusion confusion;                   ///< summed over splits
  /// \brief category-subsampled: per n, accuracy mean and sd over that n's trials.
  std::vector<int> curve_n;
  /// \brief category-subsampled: the accuracy for each curve_n.
  std::vector<MeanSd> curve;
  /// \brief Messages of the training (e.g. solver warnings).
  std::vector<std::string> notes;
  /// \brief Several descriptors: the block weights used in each split (given, or chosen by
  /// cross-validation on that split's training frames, folds by video).
  std::vector<std::map<std::string, double>> block_weights;
  /// \brief train_cv: per split, the fraction of training frames classified correctly when
  /// their video is held out (folds by video), and its mean +- sd over splits.
  std::vector<double> train_cv;
  /// \brief train_cv: mean +- sd of `train_cv` over splits.
  MeanSd train_cv_summary;
};

/// \brief Everything evaluate() found; written by toJson(), writeReport(), summaryTable().
struct EvaluationReport {
  /// \brief The protocol name (or "greedy").
  std::string protocol;
  /// \brief What was recognised.
  LabelKind label = LabelKind::Instance;
  /// \brief The splits evaluated.
  std::vector<Split> splits;
  /// \brief One result per method.
  std::vector<MethodResult> results;
  /// \brief greedy: descriptors in the order chosen, and the accuracy after each addition.
  std::vector<std::string> greedy_order;
  /// \brief greedy: the accuracy after each addition.
  std::vector<MeanSd> greedy_accuracy;
  std::vector<std::string> failed_frames;  ///< from the store, for the record
  /// \brief Wall-clock time of the evaluation.
  double seconds = 0;
  /// \brief A one-split report (only_split): its 1-based index and the protocol's split count;
  /// 0 for a report of every split. toJson then also records the split's frame lists
  /// ("only_trial"), so mergeTrialReports (trial_merge.h) can rebuild the full report.
  int only_split = 0;
  /// \brief only_split: the protocol's split count; 0 otherwise.
  int split_count = 0;
  /// \brief Out of core (EvaluationOptions::blocks_from): store rows per block, and the
  /// blocks of the store's rows; 0 for the in-memory path. toJson writes them as
  /// "training" (with memory_budget) only when out of core.
  long block_rows = 0;
  std::size_t row_blocks = 0;
  std::uint64_t memory_budget = 0;  ///< the budget the run was planned for (0: not recorded)
};

/// \brief Trains and tests every method under options.protocol.
/// \param store the feature store (unchanged).
/// \param options what to run.
/// \return the report.
/// \throws std::invalid_argument when the store holds no frames, cannot support the
/// protocol (unknown name, makeSplits()) or lacks a
/// requested descriptor, or only_split is out of range or used with greedy.
EvaluationReport evaluate(const pipeline::FeatureStore& store, const EvaluationOptions& options);
/// \brief The same results, for a caller that no longer needs the store's features.
///
/// The
/// combination (evaluated last) is then trained and tested on one design matrix of every
/// frame built while the store's blocks are released (ObjectClassifier::takeDesign), so
/// the peak memory is about the features plus one block instead of twice the features.
/// Only when that matrix does not depend on the training frames (no covariance block, no
/// automatic block weights); otherwise as evaluate(const FeatureStore&). The store's
/// features are empty afterwards.
/// \throws std::invalid_argument as evaluate(const FeatureStore&).
EvaluationReport evaluate(pipeline::FeatureStore&& store, const EvaluationOptions& options);

/// \brief The metrics JSON of a report (what kdes_train --json writes; reportFromJson()
/// reads it back).
nlohmann::json toJson(const EvaluationReport& r);
/// \brief Writes report.md and the plots (confusion_<method>.png, accuracy_vs_categories.png,
/// greedy.png) into `dir` (created).
/// \return the paths written.
/// \throws std::runtime_error when the folder cannot be created or a file cannot be written.
std::vector<std::string> writeReport(const EvaluationReport& r, const std::string& dir);
/// \brief The accuracy table as plain text (what kdes_train prints).
std::string summaryTable(const EvaluationReport& r);
/// \brief What the splits left out (Split::excluded: categories with one instance, instances
/// without training frames, ...), counted ("left out: 8 of 10 categories") and listed;
/// empty when nothing was. Part of summaryTable() and of report.md.
std::string excludedSummary(const EvaluationReport& r);

}  // namespace kdes::eval
