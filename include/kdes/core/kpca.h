#pragma once
// Kernel-PCA projection learned from a basis Gram matrix K (N x N).
//
// Package (kdes_2.0, default): double-centre K, Kc = (I - 1/N) K (I - 1/N); keep the top
// `dim` eigenvectors of Kc with unit 2-norm as rows of E (dim x N). A descriptor is
// E r, where r is the UNCENTRED kernel map of a patch against the basis (r_j = sum over
// pixels of weight x kernel to basis element j).
//
// Paper normalisation (option): rows scaled so F(P).F(Q) approximates the match kernel
// K(P, Q) = r_P^T K^-1 r_Q: E = Lambda^{-1/2} V^T from the eigen-decomposition of the
// UNCENTRED K (the Nystrom approximation restricted to the top `dim` eigenpairs).
//
// Eigenvalues tied at the cut make E defined only up to a rotation inside the tied
// eigenspace: compare descriptors through inner products, not component by component.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace kdes::core {

/// \brief How the rows of the projection E are normalised.
enum class KpcaNormalization {
  Package,  ///< unit eigenvectors of the double-centred Gram (reference package)
  Paper,    ///< Lambda^{-1/2} V^T of the uncentred Gram: inner products ~ match kernel
};

/// \brief The projection of a Kronecker-structured basis written in the factors' eigenbases.
///
/// When the basis Gram is K = K_{m-1} (x) ... (x) K_0 (factor 0's index fastest), the
/// eigenvectors of K are Kronecker products w_i = U_{m-1}(:, i_{m-1}) (x) ... (x) U_0(:, i_0)
/// of the factors' eigenvectors, and every row of E is a combination of a few of them:
///   E = coefficients * W^T,   W = [w_s for s in support]   (N x |support|).
/// So E r = coefficients * (W^T r): a descriptor only needs the |support| coordinates of
/// its kernel map in the eigenbasis, which a separable kernel map gives without ever
/// forming the N-dimensional map (see kernel_map.h).
struct KroneckerStructure {
  std::vector<Eigen::MatrixXd> factor_eigenvectors;  ///< U_d (n_d x n_d), columns by descending eigenvalue
  std::vector<Eigen::VectorXd> factor_eigenvalues;   ///< descending
  std::vector<Eigen::Index> support;  ///< flat eigen-coordinates used by E (factor 0 fastest), ascending
  Eigen::MatrixXd coefficients;       ///< dim x |support|

  std::vector<int> factorSizes() const;
  /// \brief Splits a flat index (factor 0 fastest) into per-factor indices.
  std::vector<int> unflatten(Eigen::Index flat) const;
  /// \brief The Kronecker eigenvector w_flat as a dense N-vector.
  Eigen::VectorXd eigenvector(Eigen::Index flat) const;
};

/// \brief A learned or given projection E from kernel maps to descriptors.
struct KernelPCAProjection {
  Eigen::MatrixXd E;            ///< dim x N projection (double; cast to float to apply)
  Eigen::VectorXd eigenvalues;  ///< the `dim` kept eigenvalues, descending (empty if E was given)
  Eigen::MatrixXf Ef;           ///< E as float, for the per-frame products
  /// \brief Set by learnKernelPCAKronecker: E in the factors' eigenbases (fast path); null otherwise.
  std::shared_ptr<const KroneckerStructure> kronecker;

  int dim() const { return static_cast<int>(E.rows()); }
  int basisSize() const { return static_cast<int>(E.cols()); }
};

/// \brief Learns the projection from a symmetric Gram matrix. Deterministic: each eigenvector's
/// sign is fixed so that its entry of largest magnitude is positive.
/// Throws std::invalid_argument if dim < 1 or dim > N. With Paper normalisation,
/// eigenvalues below 1e-12 * max are dropped from the scaling (their rows are zero).
/// \param gram           N x N basis Gram matrix
/// \param dim            rows of E, in [1, N]
/// \param normalization  Package (centred, unit rows) or Paper (Lambda^{-1/2} V^T)
KernelPCAProjection learnKernelPCA(const Eigen::MatrixXd& gram, int dim,
                                   KpcaNormalization normalization = KpcaNormalization::Package);

/// \brief The same projection for a Gram matrix given as a Kronecker product of small factors,
/// K = kron(factors[m-1], ..., factors[0]) (factors[0]'s index fastest: the joint basis
/// order of jointGram and of the reference package's ndgrid). Exact, and cheap even for
/// N = 6400: with K = V Lambda V^T known from the factors, double centring is the
/// compression of Lambda to the complement of z = V^T 1 / sqrt(N); z vanishes (exactly,
/// up to rounding below 1e-9) on eigenvectors with an antisymmetric factor, so only the
/// few eigen-coordinates S where z != 0 mix, in a small |S| x |S| eigenproblem; every other
/// eigenvector of K stays an eigenvector of the centred Gram with the same eigenvalue.
/// Same conventions as learnKernelPCA (unit rows, sign: largest-magnitude entry positive,
/// Paper scaling drops eigenvalues below 1e-12 * max). Ties are ordered by eigenvalue, then
/// by kind and flat index, so the result is deterministic. Fills `kronecker`.
/// Throws std::invalid_argument for no factors, a non-square factor, or dim not in [1, N].
KernelPCAProjection learnKernelPCAKronecker(const std::vector<Eigen::MatrixXd>& factors, int dim,
                                            KpcaNormalization normalization = KpcaNormalization::Package);

/// \brief Wraps an explicitly given projection (e.g. the reference package's eigvectors), dim x N.
/// No eigenvalues, no Kronecker structure: descriptors use the dense product.
KernelPCAProjection projectionFromMatrix(const Eigen::MatrixXd& E);

/// \brief Process-wide cache of projections keyed by a string describing the parameter set
/// (e.g. "gradient:o10x10:g5:s5x5:g3:d200:package"). `build` runs once per key, even
/// when several threads ask at once. The returned object is immutable and shared.
/// \param key    the parameter set; equal keys must mean equal projections
/// \param build  learns the projection (called at most once per key, in the first caller)
std::shared_ptr<const KernelPCAProjection> cachedProjection(
    const std::string& key, const std::function<KernelPCAProjection()>& build);

}  // namespace kdes::core
