#pragma once
// Frame identifiers of the RGB-D Object Dataset: <category>_<instance>_<video>_<frame>,
// parsed from the right so categories may contain underscores
// ("coffee_mug_1_2_33" is category coffee_mug, instance 1, video 2, frame 33).
#include <optional>
#include <string>
#include <tuple>

namespace kdes::frames {

/// \brief Identifier of one frame: <category>_<instance>_<video>_<frame>.
struct FrameId {
  /// \brief Category name (may contain underscores, e.g. "coffee_mug").
  std::string category;
  /// \brief Instance number within the category.
  int instance = 0;
  /// \brief Video number of the instance.
  int video = 0;
  /// \brief Frame number within the video.
  int frame = 0;

  /// \brief The full frame name.
  /// \return e.g. "coffee_mug_1_2_33"
  std::string name() const;
  /// \brief "coffee_mug_1": the instance label used by instance recognition.
  /// \return "<category>_<instance>".
  std::string instanceName() const;

  /// \brief Natural order: category, then instance, video and frame numerically.
  friend bool operator<(const FrameId& a, const FrameId& b) {
    return std::tie(a.category, a.instance, a.video, a.frame) <
           std::tie(b.category, b.instance, b.video, b.frame);
  }
  /// \brief Equal when category, instance, video and frame are all equal.
  friend bool operator==(const FrameId& a, const FrameId& b) {
    return std::tie(a.category, a.instance, a.video, a.frame) ==
           std::tie(b.category, b.instance, b.video, b.frame);
  }
  /// \brief Negation of operator==.
  friend bool operator!=(const FrameId& a, const FrameId& b) { return !(a == b); }
};

/// \brief Parses a frame stem ("apple_1_2_33", no suffix), from the right.
/// \param stem the file stem.
/// \return the identifier, or nullopt when the last three
/// underscore-separated tokens are not non-negative integers or the category is empty.
std::optional<FrameId> parseFrameId(const std::string& stem);

/// \brief The kinds of file a frame consists of: Color (crop / full PNG), Depth
/// (_depthcrop / _depth PNG), Mask (_maskcrop / _mask PNG), Location (_loc.txt).
enum class FrameFileKind { Color, Depth, Mask, Location };

/// \brief Splits a file name of a frame into its stem and kind.
///
/// Recognised suffixes: the crop
/// files (_crop.png, _depthcrop.png, _maskcrop.png, _loc.txt) and the full 640x480
/// frames (.png, _depth.png, _mask.png).
/// \param filename a file name (no folder).
/// \param[out] stem the name without the suffix.
/// \param[out] kind which file of the frame it is.
/// \param[out] full_frame true for the full 640x480 frame files, false for crop files.
/// \return false for any other name.
bool splitFrameFileName(const std::string& filename, std::string& stem, FrameFileKind& kind,
                        bool& full_frame);

}  // namespace kdes::frames
