#pragma once
// How the dense image descriptors (dense_image_kdes.h) convert their inputs.
//
// Inputs (OpenCV types, as kdes::frames::RGBDFrame holds them):
//   - CV_16UC1 depth in millimetres (0 = no reading) -> metres (mm / 1000), never resized;
//     missing readings stay 0 and make edges, as in the reference package.
//   - CV_8UC3 colour in BGR order -> first resized by the package's rule (ResizeRule),
//     then, for gradient and LBP, grey intensity round(0.298936 R + 0.587043 G +
//     0.114021 B) / 255 (MATLAB's rgb2gray on uint8 followed by im2double).
//   A mask (CV_8UC1 of the input's size, or empty) is resized with a colour crop
//   (nearest neighbour), so it keeps selecting the same pixels.
#include <opencv2/core.hpp>
#include <string>

namespace kdes::image {

/// \brief The package's resize rule for colour crops (gen_kdes_batch.m: maxsize 300, minsize 45,
/// bicubic). Faithful to its quirk: both tests use the ORIGINAL size, and the second scale
/// factor is 45 / original shorter side. Output size = ceil(scale * size) per axis (as
/// MATLAB's imresize). Interpolation: OpenCV bicubic when enlarging, area averaging when
/// shrinking (MATLAB's bicubic with antialiasing; not bit-identical).
struct ResizeRule {
  bool enabled = true;  ///< false: never resize
  int max_side = 300;   ///< longer side above this: scale it to this
  int min_side = 45;    ///< shorter side below this: scale it to this
};

/// \brief Applies the resize rule to a CV_8UC3 image (returned unchanged if not triggered).
cv::Mat resizeLikePackage(const cv::Mat& bgr, const ResizeRule& rule);

/// \brief MATLAB rgb2gray (uint8, rounded) then im2double: CV_64FC1 in [0, 1]. Input CV_8UC3 BGR.
cv::Mat greyIntensity(const cv::Mat& bgr);

/// \brief CV_16UC1 millimetres -> CV_64FC1 metres.
cv::Mat depthMetres(const cv::Mat& depth_mm);

/// \brief An input after conversion: the pixels a descriptor's attributes are computed from,
/// and the mask at their size (nearest neighbour) or empty.
struct ConvertedImage {
  cv::Mat pixels;
  cv::Mat mask;
};

/// \brief The scalar image of gradient and LBP: CV_64FC1 depth in metres, or the grey
/// intensity of the resized colour crop.
/// \param image  CV_16UC1 depth (mm) or CV_8UC3 colour (BGR); any other type, or an empty
///               image, throws std::invalid_argument naming `who` and the expected types
/// \param mask   empty, or CV_8UC1 of the image's size (else std::invalid_argument)
/// \param rule   the resize rule for colour (depth is never resized)
/// \param who    the caller's name for error messages
ConvertedImage convertToScalar(const cv::Mat& image, const cv::Mat& mask, const ResizeRule& rule,
                               const std::string& who);

/// \brief The colour crop of the colour descriptor: CV_8UC3 BGR, resized by the rule.
/// \param image  CV_8UC3 colour (BGR); any other type, or an empty image, throws
///               std::invalid_argument naming `who`
/// \param mask, rule, who  as for convertToScalar()
ConvertedImage convertColour(const cv::Mat& image, const cv::Mat& mask, const ResizeRule& rule,
                             const std::string& who);

/// \brief Checks a mask against an image size (empty is fine); throws std::invalid_argument
/// naming `who`.
void checkMask(const cv::Mat& mask, int width, int height, const std::string& who);

}  // namespace kdes::image
