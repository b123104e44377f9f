#include "kdes/io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace kdes::io {
namespace fs = std::filesystem;

std::string temporaryTemplate(const std::string& path) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  return (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
}

void syncParentFolder(const std::string& path) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  writeFileAtomically(path, bytes.data(), bytes.size());
}

void writeFileAtomically(const std::string& path, const char* data, std::size_t size) {
  writeFileAtomically(path, {{data, size}});
}

void writeFileAtomically(const std::string& path, const std::vector<std::pair<const char*, std::size_t>>& pieces) {
  std::string tmpl = temporaryTemplate(path);
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw std::runtime_error(path + ": cannot create a temporary file: " + std::strerror(errno));
  for (const auto& [data, size] : pieces) {
    const char* p = data;
    std::size_t left = size;
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = n < 0 ? std::strerror(errno) : "no bytes written";
        ::close(fd);
        ::unlink(tmpl.c_str());
        throw std::runtime_error(path + ": write failed: " + why);
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }
  const int synced = ::fsync(fd);
  const int sync_errno = errno;
  const int closed = ::close(fd);
  if (synced != 0 || closed != 0) {
    const std::string why = std::strerror(synced != 0 ? sync_errno : errno);
    ::unlink(tmpl.c_str());
    throw std::runtime_error(path + ": cannot flush to disk: " + why);
  }
  ::chmod(tmpl.c_str(), 0644);
  if (::rename(tmpl.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmpl.c_str());
    throw std::runtime_error(path + ": cannot rename the temporary file into place: " + why);
  }
  syncParentFolder(path);
}

}  // namespace kdes::io
