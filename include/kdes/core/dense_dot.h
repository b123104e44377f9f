#pragma once
// Dot products and axpy of float32 rows against float64 vectors, accumulated in double:
// the inner loops of the in-place linear SVM (learning/dual_cd_svm.h), where a feature
// row stays float32 where it is and the weights are double (as liblinear keeps them).
//
// On CPUs with AVX2 and FMA (checked once at run time, src/core/simd.h) the
// loops use 256-bit instructions: 8 floats widened to two 4-double vectors, fused
// multiply-add into four accumulators. The file includes no PCL header and is compiled
// without -m flags: only the AVX2 functions carry __attribute__((target("avx2,fma"))).
// The portable path sums in a different order, so the two may differ in the last bits;
// a given machine always takes the same path, so results do not depend on thread count.
#include <cstddef>

namespace kdes::core {

/// \brief sum_k x[k] * w[k] in double.
/// \param x  n float32 values (a feature row, in place)
/// \param w  n float64 weights
/// \param n  length
double dotFloatDouble(const float* x, const double* w, std::size_t n);
/// \brief w[k] += a * x[k].
void axpyFloatDouble(double a, const float* x, double* w, std::size_t n);
/// \brief sum_k x[k]^2 in double.
double squaredNormFloat(const float* x, std::size_t n);
/// \brief True when the AVX2/FMA loops are used on this CPU.
bool denseDotUsesAvx2();

}  // namespace kdes::core
