#pragma once
// Colour kernel descriptor (Bo, Ren, Fox; kdes_2.0 rgbkdes_dense / nrgbkdes_dense) over an
// RGB crop.
//
// Plain (package "rgbkdes"): c_z = (R, G, B) / 255, every pixel weighs 1 / patch^2:
//   r_P(t, k) = (1 / 256) sum_z exp(-gamma_c ||c_z - b_t||^2) exp(-gamma_s ||pos_z - s_k||^2)
// with b_t a 5 x 5 x 5 grid over [0, 1]^3 (t = ir + 5 ig + 25 ib, red fastest), gamma_c = 5,
// the 5 x 5 spatial grid with gamma_s = 3 (same conventions as GradientKDES); 3125 entries
// projected to 200 (kernel PCA of the joint basis, gen_basis.m: dim 200).
//
// Normalised (package "nrgbkdes", lighting-robust; used for instance recognition):
//   mu = 5 x 5 box mean (zero padding) of the channel mean (R + G + B) / 3,
//   v = sqrt(5 x 5 box mean of sum_ch (c - mu)^2 + 0.001),  c' = (c - mu) / v / 4,
// pixel weight w_z = v_z / max(||v||_2, 0.8) over the patch, kernel on c' (same grid).
//
// Input: CV_8UC3 in BGR order (kdes::frames::RGBDFrame), resized by the package's rule first
// (ResizeRule: positions and image size then refer to the resized crop). Mask: common.h.
#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>

#include "kdes/core/kpca.h"
#include "kdes/core/local_descriptors.h"
#include "kdes/image/common.h"

namespace kdes::image {

namespace detail {
struct FactorPlan;
}

enum class ColorVariant {
  RGB,            ///< plain colour, mean over the patch (package rgbkdes)
  NormalizedRGB,  ///< locally normalised colour, contrast weights (package nrgbkdes)
};

struct ColorKDESParams {
  GridParams grid;
  ColorVariant variant = ColorVariant::RGB;
  int color_grid = 5;          ///< 5 x 5 x 5 over [0, 1]^3
  double gamma_c = 5.0;        ///< package kparam(1:3)
  int spatial_grid = 5;
  double gamma_s = 3.0;        ///< package kparam(4:5)
  int dim = 200;
  // Normalised variant (nrgb_trans.m)
  int nrgb_window = 5;         ///< box filter size
  double nrgb_epsilon = 0.001; ///< added to the local variance
  double nrgb_divisor = 4.0;   ///< c' = (c - mu) / v / 4
  WeightNormalization weights = WeightNormalization::Package;
  double contrast = 0.8;
  double paper_epsilon = 1e-4;
  core::KpcaNormalization normalization = core::KpcaNormalization::Package;
  ResizeRule resize;
};

class ColorKDES {
 public:
  explicit ColorKDES(const ColorKDESParams& params = {});
  ~ColorKDES();
  ColorKDES(const ColorKDES&);
  ColorKDES& operator=(const ColorKDES&);

  const ColorKDESParams& params() const { return params_; }
  void setParams(const ColorKDESParams& params);
  void setProjection(const Eigen::MatrixXd& E);
  const core::KernelPCAProjection& projection() const { return *projection_; }
  int basisSize() const;

  /// image: CV_8UC3 (BGR); mask as in common.h. Throws std::invalid_argument otherwise.
  void compute(const cv::Mat& image, const cv::Mat& mask, LocalDescriptors& out) const;
  LocalDescriptors compute(const cv::Mat& image, const cv::Mat& mask = cv::Mat()) const;
  Eigen::MatrixXd rawKernelMaps(const cv::Mat& image, const cv::Mat& mask = cv::Mat()) const;
  double flopsPerFrame(int width, int height) const;

 private:
  void rebuild();
  ColorKDESParams params_;
  std::shared_ptr<const core::KernelPCAProjection> projection_;
  std::shared_ptr<const detail::FactorPlan> plan_;
};

/// Factor Grams in learnKernelPCAKronecker order: R, G, B, vertical, horizontal.
std::vector<Eigen::MatrixXd> colorBasisFactors(const ColorKDESParams& params);

}  // namespace kdes::image
