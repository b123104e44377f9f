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

/// \brief The files of one frame; only the depth file is required.
struct FramePaths {
  std::string color;     ///< may be empty or missing on disk (fallback)
  std::string depth;     ///< required
  std::string mask;      ///< may be empty or missing on disk (fallback)
  std::string location;  ///< may be empty or missing on disk (fallback)

  /// \brief The crop-format paths of <dir>/<stem>_{crop,depthcrop,maskcrop}.png, _loc.txt.
  /// \param dir the folder holding the files.
  /// \param stem the frame stem ("apple_1_2_33").
  /// \return the four paths (whether or not the files exist).
  static FramePaths forCrop(const std::string& dir, const std::string& stem);
};

/// \brief One decoded RGB-D frame (crop format), as loadFrame() returns it.
struct RGBDFrame {
  /// \brief The frame's identifier.
  FrameId id;
  cv::Mat color;  ///< CV_8UC3, BGR (OpenCV's order; the PNG holds RGB), or empty
  cv::Mat depth;  ///< CV_16UC1, millimetres, 0 = no reading
  cv::Mat mask;   ///< CV_8UC1, 255 = object, 0 = background; same size as depth
  /// \brief Crop top-left in the full frame, 0-based (x = column): _loc.txt minus one.
  cv::Point top_left{0, 0};
  /// \brief False when _loc.txt was missing and the crop was assumed centred on the
  /// principal point (back-projection then approximate).
  bool has_location = false;
  /// \brief Messages describing the fallbacks taken.
  std::vector<std::string> warnings;  ///< fallbacks taken while loading

  /// \brief Crop width in pixels (of the depth image).
  int width() const { return depth.cols; }
  /// \brief Crop height in pixels (of the depth image).
  int height() const { return depth.rows; }
  /// \brief True when a colour image was loaded (false for depth-only data).
  bool hasColor() const { return !color.empty(); }
};

/// \brief Loads a frame, taking the fallbacks described above for missing optional files.
/// \param paths the frame's files; `id` is taken from the depth file's name when it
/// parses (BadName otherwise).
/// \return the decoded frame, with a warning per fallback taken.
/// \throws FrameError naming the file for: missing depth file, unreadable
/// file (a folder, pipe or device; a dangling link, also in place of an optional file),
/// corrupt or truncated PNG, 8-bit or colour depth, non-8-bit-colour colour image,
/// empty image, size mismatch between colour/depth/mask, unparsable _loc.txt, no valid
/// depth (all zero, or all zero inside the mask).
RGBDFrame loadFrame(const FramePaths& paths);

/// \brief Decodes a depth PNG. Decoders shared by loadFrame and the fuzz harnesses.
/// \param bytes the file contents.
/// \param what names the source in errors.
/// \return the depth image, CV_16UC1 (mm).
/// \throws FrameError CorruptImage (empty, truncated or undecodable), EmptyImage, or
/// WrongType when the image is not 16-bit single-channel.
cv::Mat decodeDepth(const std::vector<unsigned char>& bytes, const std::string& what);
/// \brief Decodes a colour PNG (shared by loadFrame and the fuzz harnesses).
/// \param bytes the file contents.
/// \param what names the source in errors.
/// \return CV_8UC3, BGR order (an alpha channel is dropped).
/// \throws FrameError CorruptImage, EmptyImage, or WrongType when not 8-bit RGB(A).
cv::Mat decodeColor(const std::vector<unsigned char>& bytes, const std::string& what);
/// \brief Decodes a mask PNG (shared by loadFrame and the fuzz harnesses).
/// \param bytes the file contents.
/// \param what names the source in errors.
/// \return CV_8UC1, 255 where the file is non-zero, 0 elsewhere.
/// \throws FrameError CorruptImage, EmptyImage, or WrongType when not single-channel.
cv::Mat decodeMask(const std::vector<unsigned char>& bytes, const std::string& what);
/// \brief Parses the text of a _loc.txt ("x,y", 1-based).
/// \param text the file contents (spaces and a trailing newline allowed).
/// \param what names the source in errors.
/// \return the 0-based top-left.
/// \throws FrameError BadLocation when the text is not "x,y", has trailing text, or the
/// values are not 1-based pixel coordinates.
cv::Point parseLocation(const std::string& text, const std::string& what);

/// \brief Reads a whole file.
/// \param path the file.
/// \return its bytes.
/// \throws FrameError MissingFile when nothing is there; Unreadable when it is not a
/// regular file or cannot be opened or read.
std::vector<unsigned char> readFileBytes(const std::string& path);

}  // namespace kdes::frames
