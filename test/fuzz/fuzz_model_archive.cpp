// libFuzzer: model files (io::ModelArchive::load, HDF5 underneath). The bytes are written
// to a temporary file; load() must return an archive or throw a std::exception (the
// documented io::ModelFileError), and a loaded archive's entries must be readable.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <filesystem>
#include <string>

#include "kdes/io/model_archive.h"

static std::string tempPath() {
  static const std::string p = (std::filesystem::temp_directory_path() / ("kdes_fuzz_archive_" + std::to_string(::getpid()) + ".h5")).string();
  return p;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = tempPath();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    const kdes::io::ModelArchive a = kdes::io::ModelArchive::load(path);
    for (const auto& n : a.names()) {
      try {
        switch (a.kind(n)) {
          case kdes::io::ModelArchive::EntryKind::String: (void)a.getString(n); break;
          case kdes::io::ModelArchive::EntryKind::Json: (void)a.getJson(n); break;
          case kdes::io::ModelArchive::EntryKind::VectorI32: (void)a.getInts(n); break;
          default: break;
        }
      } catch (const std::exception&) {
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
