#include "kdes/image/input_conversion.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace kdes::image {

namespace {

cv::Mat resizeBy(const cv::Mat& img, double scale) {
  const int w = static_cast<int>(std::ceil(scale * img.cols - 1e-9));
  const int h = static_cast<int>(std::ceil(scale * img.rows - 1e-9));
  cv::Mat out;
  cv::resize(img, out, cv::Size(std::max(w, 1), std::max(h, 1)), 0, 0, scale < 1.0 ? cv::INTER_AREA : cv::INTER_CUBIC);
  return out;
}

}  // namespace

cv::Mat resizeLikePackage(const cv::Mat& bgr, const ResizeRule& rule) {
  if (!rule.enabled || bgr.empty()) return bgr;
  // gen_kdes_batch.m computes both tests from the original size.
  const int h = bgr.rows, w = bgr.cols;
  cv::Mat out = bgr;
  if (std::max(h, w) > rule.max_side) out = resizeBy(out, static_cast<double>(rule.max_side) / std::max(h, w));
  if (std::min(h, w) < rule.min_side) out = resizeBy(out, static_cast<double>(rule.min_side) / std::min(h, w));
  return out;
}

cv::Mat greyIntensity(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("greyIntensity: expected CV_8UC3 (BGR) colour");
  cv::Mat grey(bgr.rows, bgr.cols, CV_64FC1);
  // MATLAB rgb2gray: the first row of inv([1 .956 .621; 1 -.272 -.647; 1 -1.106 1.703]).
  const double wr = 0.298936021293775, wg = 0.587043074451121, wb = 0.114020904255103;
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* src = bgr.ptr<cv::Vec3b>(y);
    double* dst = grey.ptr<double>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const double v = wr * src[x][2] + wg * src[x][1] + wb * src[x][0];
      dst[x] = std::min(255.0, std::floor(v + 0.5)) / 255.0;
    }
  }
  return grey;
}

cv::Mat depthMetres(const cv::Mat& depth_mm) {
  if (depth_mm.type() != CV_16UC1) throw std::invalid_argument("depthMetres: expected CV_16UC1 depth in millimetres");
  cv::Mat m(depth_mm.rows, depth_mm.cols, CV_64FC1);
  for (int y = 0; y < depth_mm.rows; ++y) {
    const std::uint16_t* src = depth_mm.ptr<std::uint16_t>(y);
    double* dst = m.ptr<double>(y);
    for (int x = 0; x < depth_mm.cols; ++x) dst[x] = static_cast<double>(src[x]) / 1000.0;
  }
  return m;
}

void checkMask(const cv::Mat& mask, int width, int height, const std::string& who) {
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1)
    throw std::invalid_argument(who + ": mask must be CV_8UC1 (non-zero = object) or empty");
  if (mask.cols != width || mask.rows != height)
    throw std::invalid_argument(who + ": mask is " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                                ", image is " + std::to_string(width) + "x" + std::to_string(height));
}

namespace {

// The image resized by the rule, and the mask with it (nearest neighbour).
ConvertedImage resizeWithMask(const cv::Mat& image, const cv::Mat& mask, const ResizeRule& rule) {
  ConvertedImage out;
  out.pixels = resizeLikePackage(image, rule);
  if (!mask.empty() && out.pixels.size() != image.size())
    cv::resize(mask, out.mask, out.pixels.size(), 0, 0, cv::INTER_NEAREST);
  else
    out.mask = mask;
  return out;
}

}  // namespace

ConvertedImage convertToScalar(const cv::Mat& image, const cv::Mat& mask, const ResizeRule& rule,
                               const std::string& who) {
  if (image.empty()) throw std::invalid_argument(who + ": empty image");
  checkMask(mask, image.cols, image.rows, who);
  if (image.type() == CV_16UC1) return {depthMetres(image), mask};
  if (image.type() == CV_8UC3) {
    ConvertedImage out = resizeWithMask(image, mask, rule);
    out.pixels = greyIntensity(out.pixels);
    return out;
  }
  throw std::invalid_argument(who + ": expected CV_16UC1 depth (mm) or CV_8UC3 colour (BGR), got type " +
                              std::to_string(image.type()));
}

ConvertedImage convertColour(const cv::Mat& image, const cv::Mat& mask, const ResizeRule& rule,
                             const std::string& who) {
  if (image.empty()) throw std::invalid_argument(who + ": empty image");
  if (image.type() != CV_8UC3)
    throw std::invalid_argument(who + ": expected CV_8UC3 colour (BGR), got type " + std::to_string(image.type()));
  checkMask(mask, image.cols, image.rows, who);
  return resizeWithMask(image, mask, rule);
}

}  // namespace kdes::image
