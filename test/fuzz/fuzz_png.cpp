// libFuzzer: PNG (any image) bytes through the frame decoders. Every input must decode
// or throw a std::exception (frames::FrameError, cv::Exception); decoded images must have
// the type the decoder promises.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "kdes/frames/rgbd_frame.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<unsigned char> bytes(data, data + size);
  try {
    const cv::Mat d = kdes::frames::decodeDepth(bytes, "fuzz_depth.png");
    if (d.empty() || d.type() != CV_16UC1) __builtin_trap();  // contract: 16-bit, one channel
  } catch (const std::exception&) {
  }
  try {
    const cv::Mat c = kdes::frames::decodeColor(bytes, "fuzz_crop.png");
    if (c.empty() || c.depth() != CV_8U) __builtin_trap();
  } catch (const std::exception&) {
  }
  try {
    const cv::Mat m = kdes::frames::decodeMask(bytes, "fuzz_maskcrop.png");
    if (m.empty()) __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
