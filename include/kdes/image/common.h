#pragma once
// Input handling shared by the dense image kernel descriptors (GradientKDES, LBPKDES,
// ColorKDES): the patch grid, how inputs are converted, and what the mask does.
//
// Inputs (OpenCV types, as kdes::frames::RGBDFrame holds them):
//   - CV_16UC1 depth in millimetres (0 = no reading) -> metres (mm / 1000), never resized;
//     missing readings stay 0 and make edges, as in the reference package.
//   - CV_8UC3 colour in BGR order -> first resized by the package's rule (ResizeRule),
//     then, for gradient and LBP, grey intensity round(0.298936 R + 0.587043 G +
//     0.114021 B) / 255 (MATLAB's rgb2gray on uint8 followed by im2double).
//   When a colour crop is resized, descriptor positions and image_width/height refer to
//   the RESIZED image (so EMK's spatial pyramid covers the same extent).
//
// Mask (optional, CV_8UC1 of the input's size, non-zero = object): it selects patches,
// never changes a descriptor's value. A patch is kept when more than patch^1.5 of its
// pixels (64 of 256 for 16 x 16) are inside the mask: the rule of the package's colour
// descriptors (rgbkdes_dense / nrgbkdes_dense), whose batch driver never passes a mask.
// The package's gradient and LBP ignore masks; an empty mask keeps every patch, which is
// the package's behaviour for all three.
//
// Output: kdes::LocalDescriptors, one float column per kept patch in the reference's
// order (y fastest), position = patch centre, 0-based: (x0 + 7.5, y0 + 7.5) for 16 x 16
// (the reference stores 1-based x0 + 8.5). An image smaller than a patch gives an empty
// result with image_width/height set.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "kdes/core/dense_grid.h"

namespace kdes::image {

/// How descriptor dimensions are weighted within a patch (gradient, LBP, normalised colour).
enum class WeightNormalization {
  Package,  ///< w / max(||w||_2, contrast), contrast = 0.8 (kdes_2.0)
  Paper,    ///< w / sqrt(sum w^2 + epsilon) (Bo, Ren, Fox)
};

/// The package's resize rule for colour crops (gen_kdes_batch.m: maxsize 300, minsize 45,
/// bicubic). Faithful to its quirk: both tests use the ORIGINAL size, and the second scale
/// factor is 45 / original shorter side. Output size = ceil(scale * size) per axis (as
/// MATLAB's imresize). Interpolation: OpenCV bicubic when enlarging, area averaging when
/// shrinking (MATLAB's bicubic with antialiasing; not bit-identical).
struct ResizeRule {
  bool enabled = true;
  int max_side = 300;
  int min_side = 45;
};

/// The dense grid and the mask rule, shared by all three descriptors.
struct GridParams {
  int patch_size = 16;  ///< package: 16
  int step = 8;         ///< package: 8
};

/// Applies the resize rule to a CV_8UC3 image (returned unchanged if not triggered).
cv::Mat resizeLikePackage(const cv::Mat& bgr, const ResizeRule& rule);

/// MATLAB rgb2gray (uint8, rounded) then im2double: CV_64FC1 in [0, 1]. Input CV_8UC3 BGR.
cv::Mat greyIntensity(const cv::Mat& bgr);

/// CV_16UC1 millimetres -> CV_64FC1 metres.
cv::Mat depthMetres(const cv::Mat& depth_mm);

/// A scalar image ready for gradient / LBP: CV_64FC1 values, and the mask resized with it
/// (nearest neighbour) or empty.
struct ScalarImage {
  cv::Mat values;
  cv::Mat mask;
};

/// Converts a CV_16UC1 depth or CV_8UC3 colour input as described above. Throws
/// std::invalid_argument naming `who` and the expected types for any other type, and for
/// a mask that is not CV_8UC1 of the image's size.
ScalarImage prepareScalarImage(const cv::Mat& image, const cv::Mat& mask, const ResizeRule& rule,
                               const std::string& who);

/// Checks a mask against an image size (empty is fine); throws std::invalid_argument.
void checkMask(const cv::Mat& mask, int width, int height, const std::string& who);

/// The centred dense grid, keeping only patches with more than patch^1.5 mask pixels when
/// `mask` is non-empty (same size as the image).
std::vector<core::GridPatch> maskedGrid(int width, int height, const GridParams& grid, const cv::Mat& mask);

}  // namespace kdes::image
