#pragma once
// Private helper of the learning layer: the checks every trainer makes of its input.
#include <Eigen/Core>
#include <vector>

namespace kdes::learning::detail {

/// 0, 1, ..., X.cols() - 1: every sample of X.
std::vector<Eigen::Index> allColumns(const Eigen::MatrixXf& X);

/// The distinct labels, ascending.
std::vector<int> distinctLabels(const std::vector<int>& labels);

/// Checks the samples X.col(columns[i]) with labels[i]: at least one, as many labels as
/// samples, every index in range, those columns finite, at least two classes. Returns the
/// distinct labels, ascending; throws std::invalid_argument starting with `who`.
std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<Eigen::Index>& columns,
                                   const std::vector<int>& labels);
/// The same for every column of X.
std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<int>& labels);

}  // namespace kdes::learning::detail
