// libFuzzer: _loc.txt text. Parses to a point or throws a std::exception.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "kdes/frames/rgbd_frame.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)kdes::frames::parseLocation(text, "fuzz_loc.txt");
  } catch (const std::exception&) {
  }
  return 0;
}
