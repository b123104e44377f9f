#pragma once
// Private helper of the pooling layer: a dense product that never depends on the number of
// OpenMP threads. Eigen splits a large GEMM over OpenMP threads when called outside a
// parallel region, and the split can change float rounding at tile edges; inside a
// parallel region (even a one-thread one) Eigen runs the product serially.
#include <Eigen/Core>

namespace kdes::pooling::detail {

/// out = a^T * b, computed serially.
template <typename A, typename B, typename Out>
void serialProductAtB(const A& a, const B& b, Out& out) {
#pragma omp parallel num_threads(1)
  { out.noalias() = a.transpose() * b; }
}

}  // namespace kdes::pooling::detail
