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

namespace detail {
struct PatternPlan;
}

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

/// \brief Local binary pattern kernel descriptor of a depth map or of a colour crop's
/// intensity (see the header comment). compute(), setProjection() (e.g. the golden
/// reference's regenerated lbpkdes eigvectors: its LBP eigenspace is degenerate, so a
/// learned basis is only equal up to rotations) and rawKernelMaps(): DenseImageKDES.
class LBPKDES : public DenseImageKDES {
 public:
  static constexpr int kPatterns = 256;

  /// \param params  checked (std::invalid_argument); the projection is learned, or
  ///                fetched from the process-wide cache
  explicit LBPKDES(const LBPKDESParams& params = {});
  ~LBPKDES() override;
  LBPKDES(const LBPKDES&);
  LBPKDES& operator=(const LBPKDES&);

  /// \brief The parameters in use.
  const LBPKDESParams& params() const { return params_; }
  /// \brief Replaces the parameters and re-derives (or fetches from the cache) the projection.
  void setParams(const LBPKDESParams& params);

  /// \brief 256 patterns x spatial (25): 6400.
  int basisSize() const override { return kPatterns * params_.spatial_grid * params_.spatial_grid; }

  /// \brief Per pixel pattern and standard deviation of a converted image: the attributes
  /// every map is built from.
  /// \param values   CV_64FC1 (as convertToScalar() gives)
  /// \param pattern  out: CV_8UC1 pattern p_z
  /// \param stddev   out: CV_64FC1 standard deviation s_z
  static void patterns(const cv::Mat& values, cv::Mat& pattern, cv::Mat& stddev);

 protected:
  const GridParams& grid() const override { return params_.grid; }
  ConvertedImage convert(const cv::Mat& image, const cv::Mat& mask) const override;
  void describe(const cv::Mat& pixels, const std::vector<core::GridPatch>& patches,
                Eigen::MatrixXf& values) const override;
  Eigen::MatrixXd kernelMaps(const cv::Mat& pixels, const std::vector<core::GridPatch>& patches) const override;
  /// Patterns and standard deviations, histograms, projection.
  double multiplyAdds(int width, int height, const std::vector<core::GridPatch>& grid_patches) const override;
  /// Precomputes E (I (x) K_pattern) (its needed columns for a learned projection).
  void planProjection() override;

 private:
  LBPKDESParams params_;
  std::shared_ptr<const detail::PatternPlan> plan_;
};

/// \brief Factor Grams in learnKernelPCAKronecker order: 8 bit factors [[1, e], [e, 1]],
/// e = exp(-gamma_b), then vertical and horizontal spatial factors.
/// \param params  checked (std::invalid_argument)
std::vector<Eigen::MatrixXd> lbpBasisFactors(const LBPKDESParams& params);

}  // namespace kdes::image
