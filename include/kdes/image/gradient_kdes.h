#pragma once
// Gradient kernel descriptor (Bo, Ren, Fox, NIPS 2010 / IROS 2011; kdes_2.0 gradkdes_dense)
// over a depth map or the intensity of a colour crop.
//
// Per pixel z: gradient (gx, gy) by 5 x 5 Gaussian-derivative filters (sigma_edge = 0.8:
// the discrete gradient of a normalised 5 x 5 Gaussian, each filter scaled so its
// absolute values sum to 2), as correlation with zero padding; magnitude
// m_z = max(||(gx, gy)||, 1e-5); orientation o_z = (gx, gy) / m_z.
// Per 16 x 16 patch P (dense grid, every 8 px, centred):
//   w_z = m_z / max(||m||_2, 0.8) over P            (package; paper: m_z / sqrt(sum m^2 + eps))
//   r_P(j, k) = sum_z w_z exp(-gamma_o ||o_z - b_j||^2) exp(-gamma_s ||pos_z - s_k||^2)
// with b_j a 10 x 10 grid over [-1, 1]^2 (j = ix + 10 iy, x = gx fastest; paper variant:
// points on the unit circle), s_k a 5 x 5 grid over [0, 1]^2 (k = a + 5 b, a compared
// with the pixel's row offset / 16, b with its column offset / 16, the package's order),
// gamma_o = 5, gamma_s = 3. r_P has 2500 entries (index j + 100 k) and the descriptor is
// F_P = E r_P with E the 200 x 2500 kernel-PCA projection of the joint basis (core/kpca.h).
//
// Input: CV_16UC1 depth (mm) or CV_8UC3 colour (BGR), converted by convertToScalar()
// (input_conversion.h). compute(), the mask and the output: dense_image_kdes.h.
#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "kdes/core/kpca.h"
#include "kdes/image/dense_image_kdes.h"

namespace kdes::image {

/// \brief Orientation basis of the gradient descriptor.
enum class OrientationBasis {
  Grid,    ///< package: orientation_grid x orientation_grid points over [-1, 1]^2
  Circle,  ///< paper: circle_points points (cos t, sin t) on the unit circle
};

/// \brief Parameters of GradientKDES (package defaults).
struct GradientKDESParams {
  GridParams grid;                    ///< 16 x 16 patches every 8 px
  double sigma_edge = 0.8;            ///< Gaussian-derivative filters, size 4 ceil(sigma) + 1 = 5
  double magnitude_floor = 1e-5;      ///< package's gvalue
  WeightNormalization weights = WeightNormalization::Package;
  double contrast = 0.8;              ///< package: w / max(||m||, contrast)
  double paper_epsilon = 1e-4;        ///< paper: w / sqrt(sum m^2 + epsilon) (assumed value)
  OrientationBasis orientation_basis = OrientationBasis::Grid;
  int orientation_grid = 10;          ///< package: 10 x 10 over [-1, 1]^2
  int circle_points = 25;             ///< paper variant only (assumed value)
  double gamma_o = 5.0;               ///< package kparam(1:2)
  int spatial_grid = 5;               ///< 5 x 5 over [0, 1]^2
  double gamma_s = 3.0;               ///< package kparam(3:4)
  int dim = 200;                      ///< package kdesdim
  core::KpcaNormalization normalization = core::KpcaNormalization::Package;
  ResizeRule resize;                  ///< colour input only
};

/// \brief Gradient kernel descriptor of a depth map or of a colour crop's intensity (see the
/// header comment): compute(), setProjection() (e.g. the reference package's gradkdes
/// eigvectors), rawKernelMaps() as in DenseImageKDES; basisSize() = attribute (100, or
/// circle_points for the paper variant) x spatial (25).
using GradientKDES = DenseImageDescriptor<GradientKDESParams>;
extern template class DenseImageDescriptor<GradientKDESParams>;

/// \brief The joint basis' factor Gram matrices in learnKernelPCAKronecker order
/// (orientation factor(s) first, then vertical and horizontal spatial factors).
/// \param params  checked (std::invalid_argument)
std::vector<Eigen::MatrixXd> gradientBasisFactors(const GradientKDESParams& params);

}  // namespace kdes::image
