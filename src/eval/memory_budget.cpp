// kdes_train's memory budget (see memory_budget.h).
#include "kdes/eval/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "kdes/eval/option_error.h"
#include "kdes/learning/blocked_dual_cd_svm.h"

namespace kdes::eval {

std::uint64_t parseMemoryLimit(const std::string& text) {
  if (text.empty() || text == "auto") return 0;
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  double unit = 1;
  if (used > 0 && used + 1 == text.size()) {
    switch (text.back()) {
      case 'K': case 'k': unit = 1024.0; break;
      case 'M': case 'm': unit = 1024.0 * 1024; break;
      case 'G': case 'g': unit = 1024.0 * 1024 * 1024; break;
      case 'T': case 't': unit = 1024.0 * 1024 * 1024 * 1024; break;
      default: used = 0;
    }
    if (used) ++used;
  }
  const double bytes = v * unit;
  if (used == 0 || used != text.size() || !std::isfinite(bytes) || bytes < 1 || bytes > 1.8e19 ||
      text.find_first_of("eExXpP") != std::string::npos)
    throw OptionError("--memory-limit: \"" + text + "\" is not a size (e.g. 512M, 4G, 2000000000) or auto");
  return static_cast<std::uint64_t>(bytes);
}

std::uint64_t autoMemoryBudget() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream ls(line.substr(13));
    std::uint64_t kib = 0;
    if (ls >> kib && kib > 0) return kib * 1024 / 10 * 8;
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 10 * 8;
  return std::uint64_t{1} << 32;  // neither known: 4 GiB
}

std::string formatBytes(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 4) v /= 1024, ++u;
  char b[32];
  if (u == 0 || v >= 100) std::snprintf(b, sizeof b, "%.0f %s", v, units[u]);
  else std::snprintf(b, sizeof b, "%.1f %s", v, units[u]);
  return b;
}

std::uint64_t inMemoryTrainingBytes(std::size_t frames, const std::vector<Eigen::Index>& dims, int classes,
                                    bool with_model) {
  std::uint64_t total = 0, largest = 0;
  for (const Eigen::Index d : dims) {
    total += static_cast<std::uint64_t>(d);
    largest = std::max<std::uint64_t>(largest, static_cast<std::uint64_t>(d));
  }
  const std::uint64_t features = total * frames * sizeof(float);
  const std::uint64_t design = with_model ? features : largest * frames * sizeof(float);
  return features + design + learning::blockedDualCDStateBytes(total, std::max(classes, 2), frames, false);
}

}  // namespace kdes::eval
