// The checks of training input (see training_input.h).
#include "training_input.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace kdes::learning::detail {

std::vector<Eigen::Index> allColumns(const Eigen::MatrixXf& X) {
  std::vector<Eigen::Index> columns(static_cast<std::size_t>(X.cols()));
  std::iota(columns.begin(), columns.end(), Eigen::Index{0});
  return columns;
}

std::vector<int> distinctLabels(const std::vector<int>& labels) {
  std::vector<int> classes(labels);
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  return classes;
}

std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<Eigen::Index>& columns,
                                   const std::vector<int>& labels) {
  if (columns.empty() || X.rows() == 0)
    throw std::invalid_argument(std::string(who) + ": no training samples");
  if (columns.size() != labels.size())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(columns.size()) +
                                " samples (columns) but " + std::to_string(labels.size()) +
                                " labels");
  for (const Eigen::Index c : columns) {
    if (c < 0 || c >= X.cols())
      throw std::invalid_argument(std::string(who) + ": sample column " + std::to_string(c) +
                                  " is outside the matrix's " + std::to_string(X.cols()) +
                                  " columns");
    if (!X.col(c).allFinite())
      throw std::invalid_argument(std::string(who) + ": the training features contain NaN or Inf");
  }
  std::vector<int> classes = distinctLabels(labels);
  if (classes.size() < 2)
    throw std::invalid_argument(std::string(who) + ": need at least two classes, got " +
                                std::to_string(classes.size()));
  return classes;
}

std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<int>& labels) {
  return checkTrainingData(who, X, allColumns(X), labels);
}

}  // namespace kdes::learning::detail
