#pragma once
// Helpers shared by the test suites: where the shared real data is, temp folders, file bytes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

namespace kdes::test {

/// ../shared beside the checkout (KDES_SHARED_DIR at configure time; override with the
/// environment variable KDES_SHARED_DIR).
inline std::filesystem::path sharedDir() {
  if (const char* env = std::getenv("KDES_SHARED_DIR")) return env;
  return KDES_SHARED_DIR;
}
inline std::filesystem::path sharedData(const std::string& name) { return sharedDir() / "data" / name; }
inline std::filesystem::path sharedReference() { return sharedDir() / "reference"; }
inline std::filesystem::path sourceDir() { return KDES_SOURCE_DIR; }

/// A file's bytes (empty when it cannot be read).
inline std::vector<char> readFileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
/// Replaces a file's content with `b` (to corrupt or cut a file in a test).
inline void writeFileBytes(const std::filesystem::path& p, const std::vector<char>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

/// A fresh folder under the system temp dir, removed when the object goes away.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "kdes") {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            (tag + "_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace kdes::test

/// Skips the current test with `what` when `cond` is false. In CI (environment CI=true) it
/// fails instead: CI installs every tool and has ../shared beside the checkout, so a skip
/// there would hide a broken test.
#define KDES_REQUIRE(cond, what)                                                      \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      const char* ci_ = std::getenv("CI");                                            \
      if (ci_ && std::string(ci_) == "true") FAIL() << what << " (CI=true: required)"; \
      GTEST_SKIP() << what << " (tests using it skip)";                                 \
    }                                                                                 \
  } while (0)

/// KDES_REQUIRE for a file or folder, e.g. the shared real data.
#define KDES_REQUIRE_PATH(path) KDES_REQUIRE(std::filesystem::exists(path), "not present: " << (path))
