#pragma once
// Internal to the image layer: how a descriptor turns per-pixel attributes into projected
// descriptors with the fewest operations the projection allows.
//
// A projection learned by core::learnKernelPCAKronecker is a combination of a few
// Kronecker eigenvectors (KroneckerStructure): descriptors then need only those
// coordinates of the kernel map in the factors' eigenbases, which the separable map
// computes directly (attribute factor vectors and Ky, Kx multiplied by the factors'
// eigenvectors, restricted to the needed indices). Any other projection (e.g. the
// reference package's matrix) uses the raw map and a dense product: the same code with
// identity transforms and every index.
#include <Eigen/Core>
#include <vector>

#include "kdes/core/dense_grid.h"
#include "kdes/core/kpca.h"

namespace kdes::image::detail {

/// Maps of the form (product of attribute factors) x (vertical a, horizontal b).
struct FactorPlan {
  int dim = 0;
  bool structured = false;
  std::vector<int> attr_sizes;                  ///< n_d of each attribute factor
  std::vector<Eigen::MatrixXf> attr_transform;  ///< n_d x n_d, applied to raw factor kernel vectors
  std::vector<std::vector<int>> attr_index;     ///< [d][r]: factor d's index of compact attribute row r
  Eigen::MatrixXf Ky, Kx;                       ///< patch x compact a, patch x compact b
  std::vector<Eigen::Index> gather;             ///< compact map row of each support element
  Eigen::MatrixXf coefficients;                 ///< dim x |support|
  // The same product, sparse: most rows of a Kronecker projection are one eigenvector.
  std::vector<int> single_row;                  ///< output row
  std::vector<Eigen::Index> single_src;         ///< compact map row it copies
  std::vector<float> single_coef;               ///< times this
  std::vector<int> mixed_row;                   ///< output rows that combine several map rows
  std::vector<Eigen::Index> mixed_src;          ///< the compact map rows they use
  Eigen::MatrixXf mixed_coef;                   ///< |mixed_row| x |mixed_src|
  bool dense_product = false;                   ///< plain coefficients * maps (explicit E)
  /// Multiply-adds of the projection per patch.
  double projectionMadds() const {
    return dense_product ? static_cast<double>(coefficients.size())
                         : static_cast<double>(single_row.size()) + static_cast<double>(mixed_coef.size());
  }
  int attributeRows() const { return attr_index.empty() ? 0 : static_cast<int>(attr_index[0].size()); }
};

/// Ky, Kx: raw 1-D spatial kernels (patch x n_a, patch x n_b). Throws std::invalid_argument
/// when P's basis size is not prod(attr_sizes) * n_a * n_b.
FactorPlan makeFactorPlan(const core::KernelPCAProjection& P, const std::vector<int>& attr_sizes,
                          const Eigen::MatrixXd& Ky, const Eigen::MatrixXd& Kx);

/// A(r, z) = w_z prod_d (attr_transform[d] * raw[d])(attr_index[d][r], z); raw[d] is n_d x P.
void attributeRows(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& raw, const Eigen::VectorXf& weights,
                   Eigen::MatrixXf& A);

/// The per-pixel transformed factor vectors g_d = attr_transform[d] * raw[d] (weights on
/// g_0), and rows [z0, z0 + count) of the attribute matrix built from them.
std::vector<Eigen::MatrixXf> transformFactors(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& raw,
                                              const Eigen::VectorXf& weights);
void attributeRowsFrom(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& g, Eigen::Index z0,
                       Eigen::Index count, Eigen::MatrixXf& A);
/// The same into dst (attributeRows() x count floats, column-major).
void attributeRowsInto(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& g, Eigen::Index z0,
                       Eigen::Index count, float* dst);

/// The whole pipeline after the raw factors: maps of every patch, tiled by grid column so
/// the attribute matrix of one column (patch x height pixels) stays in cache.
void tiledKernelMaps(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& g, int width, int height,
                     const std::vector<core::GridPatch>& patches, int patch_size, Eigen::MatrixXf& maps);

/// F = coefficients * maps(gather, :).
Eigen::MatrixXf projectMaps(const FactorPlan& plan, const Eigen::MatrixXf& maps);

/// Multiply-adds of tiledKernelMaps and projectMaps for the patches of a dense grid
/// (patch_size, step) over an image of the given height.
double tiledMapMadds(const FactorPlan& plan, const std::vector<core::GridPatch>& patches, int height, int patch_size,
                     int step);

/// Maps over a discrete attribute (LBP patterns): F = Q * H with H(p + n_p * j, patch) =
/// sum over the patch's pixels with pattern p of w * Ky(i, pair_a[j]) * Kx(c, pair_b[j]).
struct PatternPlan {
  int dim = 0;
  bool structured = false;
  int n_patterns = 0;
  Eigen::MatrixXf Ky, Kx;              ///< patch x compact a, patch x compact b
  std::vector<int> pair_a, pair_b;     ///< compact spatial index pairs
  Eigen::MatrixXf Q;                   ///< dim x (n_patterns * pairs)
};

/// attr_grams: the attribute factors' Gram matrices (their Kronecker product is the
/// pattern kernel, factor 0 = the pattern's bit 0).
PatternPlan makePatternPlan(const core::KernelPCAProjection& P, const std::vector<Eigen::MatrixXd>& attr_grams,
                            const Eigen::MatrixXd& Ky, const Eigen::MatrixXd& Kx);

}  // namespace kdes::image::detail
