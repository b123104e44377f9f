#pragma once
// Internal to the image layer (not installed): operations on pixel arrays that more than
// one descriptor uses. Arrays are Eigen column-major H x W (pixel (x, y) at y + H x,
// MATLAB's layout, so flat pixel order is the reference package's).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "kdes/core/dense_grid.h"
#include "kdes/image/dense_image_kdes.h"

namespace kdes::image::detail {

/// CV_64FC1 -> column-major H x W array.
Eigen::ArrayXXd toEigen(const cv::Mat& values);

/// MATLAB filter2(F, I, 'same'): correlation, zero padding, F centred (odd size).
Eigen::ArrayXXd correlateZeroPad(const Eigen::ArrayXXd& I, const Eigen::MatrixXd& F);

/// Sum of `values` over each patch.
Eigen::VectorXd patchSums(const Eigen::ArrayXXd& values, const std::vector<core::GridPatch>& patches, int patch_size);

/// The per-patch scale of the pixel weights w: 1 / max(||w||_2, contrast) (package) or
/// 1 / sqrt(sum w^2 + epsilon) (paper), ||w|| over the patch's pixels.
Eigen::VectorXd contrastScales(const Eigen::ArrayXXd& weights, const std::vector<core::GridPatch>& patches,
                               int patch_size, WeightNormalization mode, double contrast, double epsilon);

/// out(k, z) = exp(-gamma (v_z - (lo + k step))^2), k = 0..n-1, out n x P column-major:
/// a Gaussian against an evenly spaced 1-D grid, by the recurrence
/// e_k = e_{k-1} exp(2 gamma step (v - lo)) exp(-gamma step^2 (2k - 1)) (2 exps per value).
void gridKernel(const Eigen::ArrayXf& v, double lo, double step, int n, double gamma, Eigen::MatrixXf& out);

/// The 1-D spatial kernel of a patch: pixel offset / patch_size against `spatial_grid`
/// points evenly spaced over [0, 1], gamma_s (patch_size x spatial_grid).
Eigen::MatrixXd spatialFactor(int patch_size, int spatial_grid, double gamma_s);

/// The Gram matrix of the 1-D spatial basis (spatial_grid points over [0, 1], gamma_s).
Eigen::MatrixXd spatialGram(int spatial_grid, double gamma_s);

/// spatialFactor and contrastScales with the fields every descriptor's parameters share
/// (grid, spatial_grid, gamma_s, weights, contrast, paper_epsilon).
template <class Params>
Eigen::MatrixXd spatialFactorOf(const Params& p) {
  return spatialFactor(p.grid.patch_size, p.spatial_grid, p.gamma_s);
}
template <class Params>
Eigen::VectorXd contrastScalesOf(const Eigen::ArrayXXd& weights, const std::vector<core::GridPatch>& patches,
                                 const Params& p) {
  return contrastScales(weights, patches, p.grid.patch_size, p.weights, p.contrast, p.paper_epsilon);
}

}  // namespace kdes::image::detail
