#pragma once
// Private helpers of the learning layer: dense matrices to liblinear/libsvm sparse
// nodes, and capturing the libraries' printing (their print hooks and rand() are
// process-global, so every use holds libraryMutex()).
#include <Eigen/Core>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "kdes/learning/linear_svm.h"

namespace kdes::learning::detail {

std::mutex& libraryMutex();

/// The print hook installed in both libraries: appends to the calling thread's capture
/// buffer (and echoes to stderr when that capture is verbose).
void printHook(const char* s);

/// Routes the calling thread's library output into a buffer while alive.
class OutputCapture {
 public:
  explicit OutputCapture(bool verbose);
  ~OutputCapture();
  OutputCapture(const OutputCapture&) = delete;
  OutputCapture& operator=(const OutputCapture&) = delete;
  const std::string& text() const { return buffer_; }

 private:
  std::string buffer_;
  std::string* previous_;
  bool previous_verbose_;
};

/// Fills converged / warnings from a library log.
void fillReport(const std::string& log, TrainingReport& report);

/// Rows of sparse nodes ({index, value}, 1-based indices, index -1 terminator) for the
/// columns of X, exact zeros skipped; with bias >= 0 an extra node (dim + 1, bias).
/// With `columns` not null, only those columns, in that order.
template <typename Node>
void denseToNodes(const Eigen::MatrixXf& X, double bias, std::vector<Node>& nodes,
                  std::vector<Node*>& rows, const std::vector<Eigen::Index>* columns = nullptr) {
  const Eigen::Index n = columns ? static_cast<Eigen::Index>(columns->size()) : X.cols(), d = X.rows();
  auto col = [&](Eigen::Index j) { return columns ? (*columns)[static_cast<std::size_t>(j)] : j; };
  std::size_t nnz = 0;
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < d; ++i) nnz += X(i, col(j)) != 0.f;
  nodes.clear();
  nodes.reserve(nnz + static_cast<std::size_t>(n) * (bias >= 0 ? 2 : 1));
  std::vector<std::size_t> start(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    start[j] = nodes.size();
    for (Eigen::Index i = 0; i < d; ++i) {
      const float v = X(i, col(j));
      if (v != 0.f) nodes.push_back(Node{static_cast<int>(i + 1), static_cast<double>(v)});
    }
    if (bias >= 0) nodes.push_back(Node{static_cast<int>(d + 1), bias});
    nodes.push_back(Node{-1, 0.0});
  }
  rows.resize(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) rows[j] = nodes.data() + start[j];
}

/// Common checks of training input; returns the sorted distinct labels.
std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<int>& labels);
/// The same for the samples X.col(columns[i]) (each index in range, those columns finite).
std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<Eigen::Index>& columns,
                                   const std::vector<int>& labels);

}  // namespace kdes::learning::detail
