#pragma once
// The training-only criterion that chooses how several descriptors are combined by default
// (docs/results.md, "The default combination of several descriptors").
//
// Candidates, simplest first:
//   (1) concatenation, equal l2 blocks
//   (2) late fusion, equal weights (scales from out-of-fold scores, weight grid {1})
//   (3) concatenation, block weights by cross-validation (auto_block_weights)
//   (4) late fusion, weights by cross-validation (fusion_weight_grid 0, 0.5, 1, 2)
//
// Criterion, per split of a protocol, on that split's TRAINING frames only: the frames are
// cut into `folds` folds (validationGroups: by instance for category labels, round-robin in
// natural order; by video for instance labels); each fold is predicted by the candidate
// trained on the other folds, and the criterion is the fraction of training frames
// predicted correctly. Nested: a candidate that chooses weights ((3), (4)) chooses them
// inside the other folds only (validationGroups of those frames), so the held-out fold
// takes no part in any of its choices. The test frames of the split are never touched.
//
// Rule (chooseByRule): start from the simplest candidate; go through the others in order
// of complexity; a candidate replaces the current choice only when its criterion (mean over
// splits) exceeds the current choice's by more than `margin` (0.005: half a point).
#include <functional>
#include <string>
#include <vector>

#include "kdes/eval/metrics.h"
#include "kdes/eval/protocols.h"
#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/feature_store.h"

namespace kdes::eval {

/// \brief One way of combining several descriptors, as classifier settings.
struct CombinationCandidate {
  std::string name;                 ///< e.g. "concatenation, equal l2 blocks"
  pipeline::ClassifierParams params;  ///< the classifier of the candidate
};

/// \brief The four candidates (1)-(4) of the header comment, simplest first, built from `base`
/// (its power, solver, seed, threads, block normalisation and block-weight grid are kept;
/// (4) uses the late-fusion grid 0, 0.5, 1, 2).
std::vector<CombinationCandidate> combinationCandidates(const pipeline::ClassifierParams& base);

/// \brief Options of combinationCriterion().
struct CriterionOptions {
  int folds = 3;          ///< outer folds (validationGroups); the inner folds are as many
  double margin = 0.005;  ///< the rule's margin, as a fraction (0.005 = half a point)
  /// \brief Progress messages (none when empty).
  std::function<void(const std::string&)> log;
};

/// \brief What combinationCriterion() found.
struct CriterionResult {
  std::vector<std::string> candidates;        ///< names, simplest first
  std::vector<std::string> splits;            ///< split names
  std::vector<std::vector<double>> accuracy;  ///< [candidate][split]: out-of-fold accuracy in [0, 1]
  std::vector<MeanSd> summary;                ///< per candidate, over splits
  std::size_t winner = 0;                     ///< index chosen by chooseByRule()
};

/// \brief The out-of-fold accuracy of one classifier on the frames `train` of a store.
/// \param store the features and frame ids.
/// \param train the frames (indices into store.frames), e.g. one split's training frames.
/// \param descriptors the blocks combined.
/// \param label what is recognised.
/// \param params the classifier.
/// \param folds folds of validationGroups() over `train`, and of the inner choices.
/// \return correct / scored frames; NaN when no fold could be trained.
/// \throws what ObjectClassifier throws.
double outOfFoldAccuracy(const pipeline::FeatureStore& store, const std::vector<int>& train,
                         const std::vector<std::string>& descriptors, LabelKind label,
                         const pipeline::ClassifierParams& params, int folds = 3);

/// \brief The criterion of every candidate on every split's training frames, and the rule's choice.
/// \throws std::invalid_argument for fewer than two descriptors, no candidate or no split;
/// what outOfFoldAccuracy() throws.
CriterionResult combinationCriterion(const pipeline::FeatureStore& store, const std::vector<std::string>& descriptors,
                                     const std::vector<Split>& splits, LabelKind label,
                                     const std::vector<CombinationCandidate>& candidates,
                                     const CriterionOptions& options = {});

/// \brief The rule: index of the chosen candidate given each candidate's mean criterion,
/// simplest first (NaN never wins).
std::size_t chooseByRule(const std::vector<double>& means, double margin);

/// \brief The criterion as a plain-text table, with the rule's choice (what kdes_train --criterion prints).
std::string criterionTable(const CriterionResult& r, double margin);

}  // namespace kdes::eval
