#pragma once
/// \file
/// \brief PNG decoding and encoding on libpng directly, with OpenCV's conventions.
///
/// The frames are PNG files. OpenCV's imgcodecs would decode them too, but linking it
/// loads GDAL and about 140 other shared libraries at every start of every program (about
/// a third of kdes_extract's start-up); libpng alone is one. The results follow
/// `cv::imdecode(bytes, cv::IMREAD_UNCHANGED)` and `cv::imencode(".png", ...)`:
///
/// - grey of 1, 2, 4 or 8 bits -> CV_8UC1, the values scaled to 0-255 (a 1-bit mask of
///   0/1 gives 0/255); 16-bit grey -> CV_16UC1 (host byte order);
/// - RGB -> CV_8UC3 or CV_16UC3 in BGR order; palette -> CV_8UC3;
/// - any alpha (an alpha channel, or a tRNS chunk on a palette) -> four channels, BGRA;
///   grey with alpha -> BGRA as well (OpenCV has no two-channel result);
/// - interlaced images are de-interlaced.
///
/// `test_frames` (PngCodec.*) checks every colour type and bit depth against OpenCV's
/// imdecode, and that encodePng round-trips through it.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace kdes::frames {

/// \brief Decodes a PNG held in memory. An empty result and a message in `error` if the
/// bytes are not a PNG, libpng rejects them (bad CRC, truncated data, ...) or the image is
/// larger than a frame can be (over 16384 pixels a side or 256 MiB decoded).
cv::Mat decodePng(const std::vector<unsigned char>& bytes, std::string* error = nullptr);

/// \brief Encodes an 8- or 16-bit image of 1, 3 (BGR) or 4 (BGRA) channels as PNG
/// (zlib level 1: fast). Throws std::invalid_argument on another type.
std::vector<unsigned char> encodePng(const cv::Mat& image);

}  // namespace kdes::frames
