#pragma once
// Private helper of the pooling layer: the exponential pass of the EMK word kernels.
//
// Given one descriptor's dots c_k = b_k . x with the K words, the word norms n_k = ||b_k||^2
// and the descriptor norm xn = ||x||^2, wordKernelColumn overwrites c with
//   k_k = exp(-gamma * max(n_k + xn - 2 c_k, 0))
// and returns the index of the first largest k_k (the descriptor's best word).
//
// On CPUs with AVX2 and FMA (simd::haveAvx2Fma, src/core/simd.h) the exponential is
// simd::expCephes8: an 8-wide Cody-Waite range reduction x = n ln2 + r, |r| <= ln2 / 2, and a
// degree-6 minimax-type polynomial for exp(r) (Cephes expf coefficients), 2^n built in the
// exponent bits. Accuracy: relative error 1.2e-7 (1 float ulp; tested < 2.5e-7) against the
// double-precision exp for every argument in [-87.3, 0]; arguments below -87.3 (results
// under 1.2e-38 = FLT_MIN) are clamped there, so no denormals are produced. Other CPUs use
// Eigen's vectorised exp (SSE2), which agrees to about 1 ulp. This translation unit
// includes no PCL header and is compiled without -m flags: only the AVX2 function carries
// a target attribute (KDES_TARGET_AVX2_FMA).
#include <cstddef>

namespace kdes::pooling::detail {

/// See the header comment. Returns the first argmax of the computed kernels (0 if K == 0).
int wordKernelColumn(float* c, const float* word_sqnorms, float xn, float gamma, std::size_t K);

/// True when the AVX2/FMA path is used on this CPU.
bool wordKernelExpUsesAvx2();

}  // namespace kdes::pooling::detail
