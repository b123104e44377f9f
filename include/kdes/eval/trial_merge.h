#pragma once
// Merging the reports of single trials (kdes_train --only-trial I, one Slurm array task
// or GNU parallel job each) into the report of the whole protocol: exactly what one
// evaluate() over every split gives (kdes_train without --only-trial), number for number.
//
// Per method: the per-split accuracies, block weights and training-cv scores in split
// order; the confusion matrix summed over splits; mean +- sd, the per-class accuracies
// and the category-subsampled curve recomputed from them the way evaluate() does; the
// notes in split order (first 20 distinct). `seconds` is the sum of the trials' times
// (the one number a single run measures differently).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kdes/eval/evaluation.h"

namespace kdes::eval {

/// \brief A report as toJson() wrote it, read back.
///
/// A one-split report's JSON ("only_trial") holds the
/// split's frame lists, which are restored; a full report's JSON holds only the splits'
/// sizes, so its splits come back without frame lists (their train/test are empty).
/// \param j the metrics JSON.
/// \return the report.
/// \throws std::invalid_argument naming the first field that is missing or malformed.
EvaluationReport reportFromJson(const nlohmann::json& j);

/// \brief The full report from one report per split (in any order).
/// \param trials one-split reports (EvaluationReport::only_split set).
/// \return the report one evaluate() over every split gives.
/// \throws std::invalid_argument
/// when they do not fit together, saying why: none given, not one-split reports, greedy
/// reports, other protocols,
/// labels, split counts, methods, classes or failed frames, a split given twice (naming
/// both) or missing (listing which).
EvaluationReport mergeTrialReports(const std::vector<EvaluationReport>& trials);

/// \brief mergeTrialReports of the metrics JSON files of single trials (kdes_train --only-trial
/// I --json FILE; kdes_train --merge-trials).
/// \param paths the metrics JSON files.
/// \return the merged report.
/// \throws std::invalid_argument naming the file
/// that cannot be read or parsed or is not a single trial's, or (prefixed "--merge-trials: ")
/// saying why the trials do not fit together.
EvaluationReport mergeTrialFiles(const std::vector<std::string>& paths);

}  // namespace kdes::eval
