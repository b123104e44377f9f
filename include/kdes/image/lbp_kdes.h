#pragma once
// Local binary pattern kernel descriptor (Bo, Ren, Fox; kdes_2.0 lbpkdes_dense / lbp_trans)
// over a depth map or the intensity of a colour crop.
//
// Per pixel z with 3 x 3 neighbourhood (zero padding outside the image):
//   bits b_z(k) = [neighbour_k >= centre], k = 0..7 in row-major order of the window
//   (top-left, top, top-right, left, right, bottom-left, bottom, bottom-right), pattern
//   p_z = sum_k b_z(k) 2^k (bit 0 fastest: the package's ndgrid order);
//   s_z = standard deviation (normalised by 8) of the 9 values.
// Per 16 x 16 patch P: w_z = s_z / max(||s||_2, 0.8) (package; paper: s_z / sqrt(sum s^2 + eps)),
//   r_P(q, k) = sum_z w_z exp(-gamma_b Hamming(p_z, q)) exp(-gamma_s ||pos_z - s_k||^2)
// against all 256 patterns q (gamma_b = 3) and the 5 x 5 spatial grid (gamma_s = 3; same
// conventions as GradientKDES); 6400 entries (q + 256 k), projected to 200.
//
// Since p_z takes 256 values, the map is computed through per-pattern tables: the
// spatially weighted pattern histogram of the patch times Q = E (I (x) K_pattern)
// (or, for the learned Kronecker projection, its few needed columns).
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

/// \brief Parameters of LBPKDES (package defaults).
struct LBPKDESParams {
  GridParams grid;                ///< 16 x 16 patches every 8 px
  WeightNormalization weights = WeightNormalization::Package;
  double contrast = 0.8;          ///< package
  double paper_epsilon = 1e-4;    ///< paper variant (assumed value)
  double gamma_b = 3.0;           ///< package kparam(1:8): exp(-3 Hamming distance)
  int spatial_grid = 5;           ///< 5 x 5 over [0, 1]^2
  double gamma_s = 3.0;           ///< spatial kernel width
  int dim = 200;                  ///< descriptor dimension
  core::KpcaNormalization normalization = core::KpcaNormalization::Package;
  ResizeRule resize;              ///< colour input only
};

/// \brief Number of local binary patterns (8 bits).
constexpr int kLbpPatterns = 256;

/// \brief Local binary pattern kernel descriptor of a depth map or of a colour crop's
/// intensity (see the header comment): compute(), setProjection() (e.g. the golden
/// reference's regenerated lbpkdes eigvectors: its LBP eigenspace is degenerate, so a
/// learned basis is only equal up to rotations), rawKernelMaps() as in DenseImageKDES;
/// basisSize() = 256 patterns x spatial (25) = 6400.
using LBPKDES = DenseImageDescriptor<LBPKDESParams>;
extern template class DenseImageDescriptor<LBPKDESParams>;

/// \brief Per pixel pattern and standard deviation of a converted image: the attributes
/// every LBP map is built from.
/// \param values   CV_64FC1 (as convertToScalar() gives)
/// \param pattern  out: CV_8UC1 pattern p_z
/// \param stddev   out: CV_64FC1 standard deviation s_z
void lbpPatterns(const cv::Mat& values, cv::Mat& pattern, cv::Mat& stddev);

/// \brief Factor Grams in learnKernelPCAKronecker order: 8 bit factors [[1, e], [e, 1]],
/// e = exp(-gamma_b), then vertical and horizontal spatial factors.
/// \param params  checked (std::invalid_argument)
std::vector<Eigen::MatrixXd> lbpBasisFactors(const LBPKDESParams& params);

}  // namespace kdes::image
