#include "kdes/frames/frame_id.h"

#include <cctype>
#include <climits>
#include <vector>

namespace kdes::frames {
namespace {

bool parseNonNegative(const std::string& s, int& out) {
  if (s.empty() || s.size() > 9) return false;
  int v = 0;
  for (char ch : s) {
    if (!std::isdigit(static_cast<unsigned char>(ch))) return false;
    v = v * 10 + (ch - '0');
  }
  out = v;
  return true;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string FrameId::name() const {
  return instanceName() + "_" + std::to_string(video) + "_" + std::to_string(frame);
}

std::string FrameId::instanceName() const { return category + "_" + std::to_string(instance); }

std::optional<FrameId> parseFrameId(const std::string& stem) {
  // Split off the last three tokens from the right.
  std::size_t end = stem.size();
  int numbers[3];
  for (int k = 2; k >= 0; --k) {
    const std::size_t us = stem.rfind('_', end == 0 ? std::string::npos : end - 1);
    if (us == std::string::npos || us + 1 > end) return std::nullopt;
    if (!parseNonNegative(stem.substr(us + 1, end - us - 1), numbers[k])) return std::nullopt;
    end = us;
  }
  if (end == 0) return std::nullopt;  // empty category
  FrameId id;
  id.category = stem.substr(0, end);
  if (id.category.front() == '_' || id.category.back() == '_') return std::nullopt;
  id.instance = numbers[0];
  id.video = numbers[1];
  id.frame = numbers[2];
  return id;
}

bool splitFrameFileName(const std::string& filename, std::string& stem, FrameFileKind& kind,
                        bool& full_frame) {
  struct Suffix {
    const char* text;
    FrameFileKind kind;
    bool full;
  };
  // Longest first: "_depthcrop.png" must win over "_crop.png" and ".png".
  static const Suffix suffixes[] = {
      {"_depthcrop.png", FrameFileKind::Depth, false},
      {"_maskcrop.png", FrameFileKind::Mask, false},
      {"_crop.png", FrameFileKind::Color, false},
      {"_loc.txt", FrameFileKind::Location, false},
      {"_depth.png", FrameFileKind::Depth, true},
      {"_mask.png", FrameFileKind::Mask, true},
      {".png", FrameFileKind::Color, true},
  };
  for (const Suffix& s : suffixes) {
    if (endsWith(filename, s.text)) {
      stem = filename.substr(0, filename.size() - std::char_traits<char>::length(s.text));
      kind = s.kind;
      full_frame = s.full;
      return !stem.empty();
    }
  }
  return false;
}

}  // namespace kdes::frames
