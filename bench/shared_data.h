#pragma once
// Where the benchmarks find the shared real data (the RGB-D Object Dataset samples and the
// reference outputs): the folder named by the environment variable KDES_SHARED_DIR when it
// is set, otherwise the one configured at build time (CMake cache variable KDES_SHARED_DIR,
// default ../shared beside the checkout), as the tests do (test/test_utils.h).
#include <cstdlib>
#include <filesystem>
#include <string>

namespace kdes::bench {

inline std::filesystem::path sharedDir() {
  if (const char* env = std::getenv("KDES_SHARED_DIR"); env != nullptr && *env != '\0') return env;
  return KDES_SHARED_DIR;
}

/// `<shared>/data/<name>`, e.g. sharedData("rgbd-object-sample").
inline std::filesystem::path sharedData(const std::string& name) {
  return sharedDir() / "data" / name;
}

/// The message of a benchmark skipped because `missing` does not exist: names the path and
/// how to point the benchmarks at the data.
inline std::string sharedDataAbsent(const std::filesystem::path& missing) {
  return "shared data absent: " + missing.string() +
         " (set KDES_SHARED_DIR to the folder holding data/, or configure with "
         "-DKDES_SHARED_DIR=...)";
}

}  // namespace kdes::bench
