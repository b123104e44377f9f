#include "kdes/eval/frame_selection.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace kdes::eval {

bool restrictsFrames(const frames::DatasetFilter& filter) {
  return !filter.categories.empty() || !filter.instances.empty() || !filter.videos.empty();
}

std::string whyNoFrames(const frames::Dataset& scanned, const frames::DatasetFilter& filter) {
  if (scanned.empty())
    return scanned.root() +
           ": no frames found (expected <category>_<instance>_<video>_<frame>_depthcrop.png files, "
           "in "
           "category/instance folders or a flat folder)";
  std::string msg;
  auto check = [&](const char* flag, const auto& wanted, auto has) {
    for (const auto& w : wanted)
      if (!has(w)) {
        std::ostringstream v;
        v << w;
        msg += std::string(msg.empty() ? "" : "; ") + "no frame matches " + flag + " " + v.str();
      }
  };
  const auto cats = scanned.categories(), insts = scanned.instances();
  check("--category", filter.categories,
        [&](const std::string& c) { return std::find(cats.begin(), cats.end(), c) != cats.end(); });
  check("--instance", filter.instances, [&](const std::string& i) {
    return std::find(insts.begin(), insts.end(), i) != insts.end();
  });
  check("--video", filter.videos, [&](int v) {
    for (const auto& e : scanned.entries())
      if (e.id.video == v) return true;
    return false;
  });
  if (msg.empty())
    msg = "no frame matches the filters together (each matches some frame on its own)";
  return scanned.root() + ": " + msg + " (" + std::to_string(scanned.size()) +
         " frames in the folder)";
}

frames::Dataset selectFrames(const std::string& root, const frames::DatasetFilter& filter,
                         const std::function<void(const std::string&)>& malformed) {
  const frames::Dataset scanned = frames::Dataset::scan(root);
  if (malformed)
    for (const auto& m : scanned.malformed()) malformed(m);
  frames::Dataset ds = scanned.filtered(filter);
  if (ds.empty()) throw std::runtime_error(whyNoFrames(scanned, filter));
  return ds;
}

}  // namespace kdes::eval
