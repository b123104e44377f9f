#pragma once
// Frame identifiers of the RGB-D Object Dataset: <category>_<instance>_<video>_<frame>,
// parsed from the right so categories may contain underscores
// ("coffee_mug_1_2_33" is category coffee_mug, instance 1, video 2, frame 33).
#include <optional>
#include <string>
#include <tuple>

namespace kdes::frames {

struct FrameId {
  std::string category;
  int instance = 0;
  int video = 0;
  int frame = 0;

  /// "coffee_mug_1_2_33"
  std::string name() const;
  /// "coffee_mug_1": the instance label used by instance recognition.
  std::string instanceName() const;

  /// Natural order: category, then instance, video and frame numerically.
  friend bool operator<(const FrameId& a, const FrameId& b) {
    return std::tie(a.category, a.instance, a.video, a.frame) <
           std::tie(b.category, b.instance, b.video, b.frame);
  }
  friend bool operator==(const FrameId& a, const FrameId& b) {
    return std::tie(a.category, a.instance, a.video, a.frame) ==
           std::tie(b.category, b.instance, b.video, b.frame);
  }
  friend bool operator!=(const FrameId& a, const FrameId& b) { return !(a == b); }
};

/// Parses a frame stem ("apple_1_2_33", no suffix). Returns nullopt when the last three
/// underscore-separated tokens are not non-negative integers or the category is empty.
std::optional<FrameId> parseFrameId(const std::string& stem);

/// The kinds of file a frame consists of.
enum class FrameFileKind { Color, Depth, Mask, Location };

/// Splits a file name of a frame into its stem and kind. Recognised suffixes: the crop
/// files (_crop.png, _depthcrop.png, _maskcrop.png, _loc.txt) and the full 640x480
/// frames (.png, _depth.png, _mask.png). Returns false for any other name.
bool splitFrameFileName(const std::string& filename, std::string& stem, FrameFileKind& kind,
                        bool& full_frame);

}  // namespace kdes::frames
