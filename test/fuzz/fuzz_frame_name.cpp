// libFuzzer: dataset file names. splitFrameFileName and parseFrameId never crash; a
// parsed id survives the round trip through its canonical name, and a split name's stem
// is a prefix of the file name.
#include <cstdint>
#include <string>

#include "kdes/frames/frame_id.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string s(reinterpret_cast<const char*>(data), size);
  if (const auto id = kdes::frames::parseFrameId(s)) {
    const auto again = kdes::frames::parseFrameId(id->name());
    if (!again || *again != *id) __builtin_trap();
    if (id->category.empty() || id->instance < 0 || id->video < 0 || id->frame < 0) __builtin_trap();
  }
  std::string stem;
  kdes::frames::FrameFileKind kind;
  bool full = false;
  if (kdes::frames::splitFrameFileName(s, stem, kind, full)) {
    if (s.compare(0, stem.size(), stem) != 0 || stem.size() >= s.size()) __builtin_trap();
  }
  return 0;
}
