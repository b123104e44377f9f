#pragma once
// Helpers of the tests that corrupt archives (test/io, test/pipeline): which ModelFileError a
// call throws, and a flipped bit inside a matrix payload found by its values.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "kdes/io/model_archive.h"
#include "test_utils.h"

namespace kdes::test {

/// The kind of the io::ModelFileError `fn()` throws (its what() in *msg); a test failure
/// when it throws none.
template <typename Fn>
io::ModelFileError::Kind modelFileError(Fn&& fn, std::string* msg = nullptr) {
  try {
    fn();
  } catch (const io::ModelFileError& e) {
    if (msg) *msg = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "no ModelFileError";
  return io::ModelFileError::Kind::Io;
}

/// Flips one bit (of byte `offset`) in the payload of a float matrix whose values are all
/// `v` (found as four consecutive copies of v in the file).
inline void flipFloatPayload(const std::filesystem::path& path, float v, std::size_t offset) {
  auto bytes = readFileBytes(path);
  const std::string one(reinterpret_cast<const char*>(&v), sizeof v);
  const std::string hay(bytes.begin(), bytes.end());
  const auto pos = hay.find(one + one + one + one);
  ASSERT_NE(pos, std::string::npos) << "payload not found in " << path;
  bytes[pos + offset] = static_cast<char>(bytes[pos + offset] ^ 0x04);
  writeFileBytes(path, bytes);
}

}  // namespace kdes::test
