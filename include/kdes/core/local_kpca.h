#pragma once
// Eigenvalues of a local Gaussian kernel matrix: the kernel PCA shape feature of Bo, Ren,
// Fox (IROS 2011), in the paper but not in the reference package.
//
// For the n points s_1..s_n of a neighbourhood, K[a, b] = exp(-gamma ||s_a - s_b||^2);
// the feature is the top L eigenvalues of K (or of K / n, the kernel-PCA covariance
// spectrum, which does not grow with the sample size), sorted descending, zero padded
// when n < L. The eigenvalues do not change under rotation or translation of the points.
//
// Fast path: exp(-gamma ||s - t||^2) = e^{-gamma |s|^2} e^{-gamma |t|^2} exp(2 gamma s.t),
// and the last factor is sum_k (2 gamma s.t)^k / k!, so with the points centred, the
// monomial features phi_alpha(s) = e^{-gamma |s|^2} sqrt((2 gamma)^|alpha| / alpha!) s^alpha
// of total degree <= D give K ~= Phi Phi^T exactly up to the series tail, and the nonzero
// eigenvalues of Phi Phi^T are those of the small m x m matrix Phi^T Phi (m = C(D + 3, 3)).
// D is the smallest degree whose tail bound  e^c c^(D+1) / (D+1)!  (c = 2 gamma max|s|^2)
// is below `tolerance`; when that needs D > max_degree the n x n matrix is solved directly.
#include <Eigen/Core>

namespace kdes::core {

struct LocalKpcaOptions {
  int num_eigenvalues = 50;    ///< L
  bool divide_by_count = true;  ///< eigenvalues of K / n (default) or of K (paper's wording)
  double tolerance = 1e-6;     ///< max entrywise error of the truncated series (eigenvalue error of K / n)
  int max_degree = 6;          ///< above this the exact solver runs (m = 84 at D = 6)
};

/// \brief points: 3 x n (any n >= 0). out: num_eigenvalues values, descending, zero padded.
/// Returns the degree D used, or -1 when the exact n x n solver ran.
int localKernelEigenvalues(const Eigen::Matrix3Xd& points, double gamma, const LocalKpcaOptions& options,
                           float* out);

/// \brief Eigenvalues (unsorted) of the symmetric matrix whose lower triangle G holds, to an
/// absolute accuracy of about m * 1e-10 * ||G||_inf (the fast path's m x m solve; tiny
/// eigenvalues are not resolved to full relative precision, which is what makes it fast).
Eigen::VectorXd symmetricEigenvaluesAbsolute(const Eigen::MatrixXd& G);

/// \brief The exact solver (n x n symmetric eigenvalues), for tests.
void localKernelEigenvaluesExact(const Eigen::Matrix3Xd& points, double gamma, const LocalKpcaOptions& options,
                                 float* out);

}  // namespace kdes::core
