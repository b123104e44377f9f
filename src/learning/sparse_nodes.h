#pragma once
// Private helper of the learning layer: dense kdes columns as liblinear/libsvm sparse rows.
// Both libraries store a sample as {index, value} nodes (feature_node, svm_node: an int and
// a double), 1-based indices, exact zeros left out, ended by a node of index -1.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace kdes::learning::detail {

/// Appends the nodes of one dense column x (float or double): its non-zero entries, then
/// with bias >= 0 the node (x.size() + 1, bias), then the -1 terminator.
template <typename Node, typename Column>
void appendNodes(const Column& x, double bias, std::vector<Node>& nodes) {
  const Eigen::Index d = x.size();
  for (Eigen::Index i = 0; i < d; ++i)
    if (x[i] != 0) nodes.push_back(Node{static_cast<int>(i + 1), static_cast<double>(x[i])});
  if (bias >= 0) nodes.push_back(Node{static_cast<int>(d + 1), bias});
  nodes.push_back(Node{-1, 0.0});
}

/// The sparse rows of the columns of X (all of them, or with `columns` not null only those,
/// in that order): `nodes` holds them back to back (reserved once, so the pointers stay
/// valid), rows[j] points at the first node of sample j.
template <typename Node, typename Matrix>
void denseToNodes(const Matrix& X, double bias, std::vector<Node>& nodes, std::vector<Node*>& rows,
                  const std::vector<Eigen::Index>* columns = nullptr) {
  const Eigen::Index n = columns ? static_cast<Eigen::Index>(columns->size()) : X.cols();
  auto col = [&](Eigen::Index j) {
    return X.col(columns ? (*columns)[static_cast<std::size_t>(j)] : j);
  };
  std::size_t nnz = 0;
  for (Eigen::Index j = 0; j < n; ++j)
    nnz += static_cast<std::size_t>((col(j).array() != typename Matrix::Scalar(0)).count());
  nodes.clear();
  nodes.reserve(nnz + static_cast<std::size_t>(n) * (bias >= 0 ? 2 : 1));
  std::vector<std::size_t> start(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    start[static_cast<std::size_t>(j)] = nodes.size();
    appendNodes(col(j), bias, nodes);
  }
  rows.resize(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j)
    rows[static_cast<std::size_t>(j)] = nodes.data() + start[static_cast<std::size_t>(j)];
}

}  // namespace kdes::learning::detail
