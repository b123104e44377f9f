#include "kdes/frames/dataset.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iomanip>
#include <map>
#include <optional>
#include <set>

namespace kdes::frames {
namespace fs = std::filesystem;

bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i]));
    const bool db = std::isdigit(static_cast<unsigned char>(b[j]));
    if (da && db) {
      std::size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      // Compare digit runs by value: strip leading zeros, then length, then digits.
      std::size_t si = i, sj = j;
      while (si + 1 < ei && a[si] == '0') ++si;
      while (sj + 1 < ej && b[sj] == '0') ++sj;
      if (ei - si != ej - sj) return ei - si < ej - sj;
      const int c = a.compare(si, ei - si, b, sj, ej - sj);
      if (c != 0) return c < 0;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

Dataset Dataset::scan(const std::string& root) {
  std::error_code ec;
  if (!fs::exists(root, ec))
    throw FrameError(FrameError::Kind::MissingFile, root, "dataset folder does not exist");
  if (!fs::is_directory(root, ec))
    throw FrameError(FrameError::Kind::Unreadable, root, "dataset root is not a folder");

  struct Group {
    FrameId id;
    FramePaths paths;
  };
  // Key: folder + stem + crop/full, so a crop and a full frame of the same name stay apart.
  std::map<std::string, Group> groups;
  Dataset ds;
  ds.root_ = root;
  // Symlinked folders are followed (subsets are often assembled from links to instance
  // folders); each real folder is listed once, so a link to an ancestor (a loop) or a
  // second link to the same folder adds nothing.
  fs::recursive_directory_iterator it(
      root, fs::directory_options::skip_permission_denied | fs::directory_options::follow_directory_symlink, ec), end;
  if (ec) throw FrameError(FrameError::Kind::Unreadable, root, "cannot list folder: " + ec.message());
  std::set<std::string> listed;  // canonical paths of the folders entered
  listed.insert(fs::weakly_canonical(root, ec).string());
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    // Anything named like a frame file is taken, whatever it is (a regular file, a folder,
    // a dangling link, a pipe): loadFrame then reports the frame as bad, naming the path,
    // instead of the frame vanishing without a message. Other folders are descended into.
    std::error_code tec;
    const bool is_dir = it->is_directory(tec);
    const std::string filename = it->path().filename().string();
    const std::string ext = it->path().extension().string();
    if (is_dir && it->is_symlink(tec)) {
      std::error_code cec;
      const fs::path real = fs::canonical(it->path(), cec);
      if (cec || !listed.insert(real.string()).second) {
        it.disable_recursion_pending();  // a loop, or a folder already listed
        continue;
      }
    } else if (is_dir) {
      std::error_code cec;
      const fs::path real = fs::canonical(it->path(), cec);
      if (!cec && !listed.insert(real.string()).second) {
        it.disable_recursion_pending();  // reached before through a link
        continue;
      }
    }
    if (ext != ".png" && ext != ".txt") continue;  // SOURCE.md, .pcd, ... are not frame files
    std::string stem;
    FrameFileKind kind;
    bool full = false;
    const bool frame_name = splitFrameFileName(filename, stem, kind, full);
    const auto id = frame_name ? parseFrameId(stem) : std::nullopt;
    if (is_dir && !id) continue;  // an ordinary folder (even if named *.png)
    if (is_dir) it.disable_recursion_pending();  // a folder in place of a frame file
    if (!id) {
      ds.malformed_.push_back(it->path().string());
      continue;
    }
    const std::string key = it->path().parent_path().string() + "/" + stem + (full ? "#full" : "#crop");
    Group& g = groups[key];
    g.id = *id;
    const std::string p = it->path().string();
    switch (kind) {
      case FrameFileKind::Color: g.paths.color = p; break;
      case FrameFileKind::Depth: g.paths.depth = p; break;
      case FrameFileKind::Mask: g.paths.mask = p; break;
      case FrameFileKind::Location: g.paths.location = p; break;
    }
  }
  for (auto& [key, g] : groups) {
    if (g.paths.depth.empty()) {
      // Colour/mask/loc without depth: not a usable frame; report its files.
      for (const std::string* p : {&g.paths.color, &g.paths.mask, &g.paths.location})
        if (!p->empty()) ds.malformed_.push_back(*p + " (no depth file for this frame)");
      continue;
    }
    ds.entries_.push_back({g.id, g.paths});
  }
  std::stable_sort(ds.entries_.begin(), ds.entries_.end(), [](const DatasetEntry& a, const DatasetEntry& b) {
    if (a.id.category != b.id.category) return naturalLess(a.id.category, b.id.category);
    if (a.id != b.id) return a.id < b.id;
    return a.paths.depth < b.paths.depth;
  });
  std::sort(ds.malformed_.begin(), ds.malformed_.end(), naturalLess);
  return ds;
}

Dataset Dataset::filtered(const DatasetFilter& filter) const {
  auto contains = [](const auto& v, const auto& x) { return v.empty() || std::find(v.begin(), v.end(), x) != v.end(); };
  Dataset out;
  out.root_ = root_;
  out.malformed_ = malformed_;
  const int k = std::max(1, filter.subsample);
  std::string current_video;
  int index_in_video = 0;
  for (const DatasetEntry& e : entries_) {
    if (!contains(filter.categories, e.id.category) || !contains(filter.instances, e.id.instanceName()) ||
        !contains(filter.videos, e.id.video))
      continue;
    const std::string video = e.id.instanceName() + "_" + std::to_string(e.id.video);
    if (video != current_video) {
      current_video = video;
      index_in_video = 0;
    }
    if (index_in_video++ % k == 0) out.entries_.push_back(e);
  }
  return out;
}

std::vector<std::string> Dataset::categories() const {
  std::vector<std::string> out;
  for (const auto& e : entries_)
    if (out.empty() || out.back() != e.id.category) out.push_back(e.id.category);
  std::sort(out.begin(), out.end(), naturalLess);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<std::string> Dataset::instances() const {
  std::vector<std::string> out;
  for (const auto& e : entries_)
    if (out.empty() || out.back() != e.id.instanceName()) out.push_back(e.id.instanceName());
  std::sort(out.begin(), out.end(), naturalLess);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void Dataset::printSummary(std::ostream& os) const {
  // instance -> video -> count, in natural order of first appearance.
  std::vector<std::pair<std::string, std::map<int, int>>> rows;
  std::map<std::string, std::string> category_of;
  std::set<int> videos;
  for (const auto& e : entries_) {
    const std::string inst = e.id.instanceName();
    if (rows.empty() || rows.back().first != inst) rows.push_back({inst, {}});
    rows.back().second[e.id.video]++;
    category_of[inst] = e.id.category;
    videos.insert(e.id.video);
  }
  os << "dataset " << root_ << ": " << entries_.size() << " frames, " << categories().size()
     << " categories, " << instances().size() << " instances\n";
  os << std::left << std::setw(20) << "category" << std::setw(24) << "instance";
  for (int v : videos) os << std::right << std::setw(8) << ("v" + std::to_string(v));
  os << std::right << std::setw(8) << "total" << "\n";
  for (const auto& [inst, counts] : rows) {
    os << std::left << std::setw(20) << category_of[inst] << std::setw(24) << inst;
    int total = 0;
    for (int v : videos) {
      const auto it = counts.find(v);
      const int c = it == counts.end() ? 0 : it->second;
      total += c;
      os << std::right << std::setw(8) << c;
    }
    os << std::right << std::setw(8) << total << "\n";
  }
  if (!malformed_.empty()) {
    os << malformed_.size() << " file(s) with names that do not parse as <category>_<instance>_<video>_<frame>:\n";
    for (std::size_t i = 0; i < malformed_.size() && i < 10; ++i) os << "  " << malformed_[i] << "\n";
    if (malformed_.size() > 10) os << "  ... and " << malformed_.size() - 10 << " more\n";
  }
}

}  // namespace kdes::frames
