#include "pcd_reader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace kdes::eval::detail {
namespace {

using ReadPcd = int (*)(const char*, void*, char*, unsigned long);

struct Module {
  ReadPcd read = nullptr;
  std::string error;
};

// The library search path of the program itself (LD_LIBRARY_PATH, its RUNPATH, ...), from
// dlinfo: dlopen by name searches the RUNPATH of its caller, which is not the program when
// a sanitizer's runtime intercepts dlopen.
std::vector<std::string> programSearchPath() {
  std::vector<std::string> dirs;
  void* program = dlopen(nullptr, RTLD_NOW);
  if (!program) return dirs;
  Dl_serinfo size{};
  if (dlinfo(program, RTLD_DI_SERINFOSIZE, &size) == 0 && size.dls_size >= sizeof(Dl_serinfo)) {
    std::vector<unsigned char> buffer(size.dls_size);
    auto* info = reinterpret_cast<Dl_serinfo*>(buffer.data());
    *info = size;
    if (dlinfo(program, RTLD_DI_SERINFOSIZE, info) == 0 && dlinfo(program, RTLD_DI_SERINFO, info) == 0)
      for (unsigned i = 0; i < info->dls_cnt; ++i) dirs.emplace_back(info->dls_serpath[i].dls_name);
  }
  dlclose(program);
  return dirs;
}

// The module is looked for at $KDES_PCD_MODULE when set, next to the object holding this
// code (libkdes.so, or a binary linking the eval layer), in the program's library search
// path, then by name. Loaded once per process and never unloaded.
const Module& module() {
  static Module m;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* name = "libkdes_pcd.so";
    std::string tried;
    void* handle = nullptr;
    const auto attempt = [&](const std::string& path) {
      if (handle) return;
      handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) tried += path + " (" + dlerror() + "); ";
    };
    if (const char* given = std::getenv("KDES_PCD_MODULE"); given && *given) attempt(given);
    Dl_info self{};
    if (dladdr(reinterpret_cast<void*>(&readPcdBlob), &self) != 0 && self.dli_fname != nullptr)
      attempt((std::filesystem::path(self.dli_fname).parent_path() / name).string());
    for (const std::string& dir : programSearchPath()) attempt((std::filesystem::path(dir) / name).string());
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
