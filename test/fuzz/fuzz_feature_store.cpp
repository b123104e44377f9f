// libFuzzer: feature stores (pipeline::FeatureStore::load over io::ModelArchive). A
// loaded store must be consistent: one column per frame in every matrix, as many
// failure reasons as failed frames.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <filesystem>
#include <string>

#include "kdes/pipeline/feature_store.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = (std::filesystem::temp_directory_path() / ("kdes_fuzz_store_" + std::to_string(::getpid()) + ".h5")).string();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    const auto s = kdes::pipeline::FeatureStore::load(path);
    for (const auto& [name, m] : s.features)
      if (static_cast<std::size_t>(m.cols()) != s.size()) __builtin_trap();
    if (s.failed_frames.size() != s.failure_reasons.size()) __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
