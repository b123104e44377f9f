#pragma once
// One RGB-D frame of the RGB-D Object Dataset (crop format) and its loader.
//
// Files of a frame <stem> in one folder:
//   <stem>_crop.png       colour crop, 8-bit RGB PNG        -> color, CV_8UC3, BGR order
//   <stem>_depthcrop.png  depth crop, 16-bit mm, 0 = none    -> depth, CV_16UC1
//   <stem>_maskcrop.png   object mask, 1-bit PNG, 0/1        -> mask, CV_8UC1, 0 or 255
//   <stem>_loc.txt        "x,y": crop top-left in the 640x480 frame, 1-based, x = column
//
// Only the depth file is required. Fallbacks (each adds a warning to the frame):
//   - no colour: color stays empty (depth-only data, e.g. rgbd-object-depthonly-sample);
//   - no mask: mask = (depth > 0), which is exact for that depth-only data, whose depth
//     is already masked;
//   - no _loc.txt: the crop is assumed centred on the principal point of the 640x480
//     frame (has_location = false), so back-projection is approximate.
// A fallback is taken only when nothing is at the path: a file that is there but cannot
// be used (a folder, a pipe, a dangling symbolic link, a corrupt PNG) is an error.
// A frame without depth (every pixel 0, or 0 wherever the mask is set) is an error
// (FrameError::Kind::NoDepth): it would give the features of an empty object.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "kdes/frames/frame_error.h"
#include "kdes/frames/frame_id.h"

namespace kdes::frames {

struct FramePaths {
  std::string color;     ///< may be empty or missing on disk (fallback)
  std::string depth;     ///< required
  std::string mask;      ///< may be empty or missing on disk (fallback)
  std::string location;  ///< may be empty or missing on disk (fallback)

  /// The crop-format paths of <dir>/<stem>_{crop,depthcrop,maskcrop}.png, _loc.txt.
  static FramePaths forCrop(const std::string& dir, const std::string& stem);
};

struct RGBDFrame {
  FrameId id;
  cv::Mat color;  ///< CV_8UC3, BGR (OpenCV's order; the PNG holds RGB), or empty
  cv::Mat depth;  ///< CV_16UC1, millimetres, 0 = no reading
  cv::Mat mask;   ///< CV_8UC1, 255 = object, 0 = background; same size as depth
  /// Crop top-left in the full frame, 0-based (x = column): _loc.txt minus one.
  cv::Point top_left{0, 0};
  bool has_location = false;
  std::vector<std::string> warnings;  ///< fallbacks taken while loading

  int width() const { return depth.cols; }
  int height() const { return depth.rows; }
  bool hasColor() const { return !color.empty(); }
};

/// Loads a frame. Throws FrameError naming the file for: missing depth file, unreadable
/// file (a folder, pipe or device; a dangling link, also in place of an optional file),
/// corrupt or truncated PNG, 8-bit or colour depth, non-8-bit-colour colour image,
/// empty image, size mismatch between colour/depth/mask, unparsable _loc.txt, no valid
/// depth (all zero, or all zero inside the mask).
/// `id` is taken from the depth file's name when it parses (BadName otherwise).
RGBDFrame loadFrame(const FramePaths& paths);

/// Decoders shared by loadFrame and the fuzz harnesses; `what` names the source in errors.
cv::Mat decodeDepth(const std::vector<unsigned char>& bytes, const std::string& what);
cv::Mat decodeColor(const std::vector<unsigned char>& bytes, const std::string& what);
cv::Mat decodeMask(const std::vector<unsigned char>& bytes, const std::string& what);
/// Parses the text of a _loc.txt ("x,y", 1-based); returns the 0-based top-left.
cv::Point parseLocation(const std::string& text, const std::string& what);

/// Reads a whole file; throws FrameError (MissingFile / Unreadable).
std::vector<unsigned char> readFileBytes(const std::string& path);

}  // namespace kdes::frames
