#include "pcd_reader.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>

namespace kdes::eval::detail {
namespace {

using ReadPcd = int (*)(const char*, void*, char*, unsigned long);

struct Module {
  ReadPcd read = nullptr;
  std::string error;
};

// The module is looked for next to the object holding this code (libkdes.so, or a test
// binary), then by name on the usual library path (LD_LIBRARY_PATH, the RUNPATH of the
// caller, the system). Loaded once per process and never unloaded.
const Module& module() {
  static Module m;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* name = "libkdes_pcd.so";
    std::string tried;
    void* handle = nullptr;
    Dl_info self{};
    if (dladdr(reinterpret_cast<void*>(&readPcdBlob), &self) != 0 && self.dli_fname != nullptr) {
      const std::filesystem::path beside = std::filesystem::path(self.dli_fname).parent_path() / name;
      handle = dlopen(beside.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) tried = beside.string() + " (" + dlerror() + "); ";
    }
    if (!handle) {
      handle = dlopen(name, RTLD_NOW | RTLD_LOCAL);
      if (!handle) tried += std::string(name) + " on the library path (" + dlerror() + ")";
    }
    if (!handle) {
      m.error = "reading .pcd files needs kdes's PCD module, which could not be loaded: tried " + tried;
      return;
    }
    m.read = reinterpret_cast<ReadPcd>(dlsym(handle, "kdes_read_pcd_v1"));
    if (!m.read) m.error = std::string(name) + " has no kdes_read_pcd_v1 (a module of another kdes version?)";
  });
  return m;
}

}  // namespace

std::string readPcdBlob(const std::string& path, pcl::PCLPointCloud2& cloud) {
  const Module& m = module();
  if (!m.read) throw std::runtime_error(path + ": " + m.error);
  char message[512] = {0};
  return m.read(path.c_str(), &cloud, message, sizeof message) == 0 ? std::string() : std::string(message);
}

}  // namespace kdes::eval::detail
