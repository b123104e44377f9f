#pragma once
// Index of an RGB-D Object Dataset folder: category/instance/<frame files>, or a flat
// folder of frame files. A frame is a stem with a depth file; the index is sorted in
// natural order (apple_2 before apple_10, frame 9 before frame 10).
#include <ostream>
#include <string>
#include <vector>

#include "kdes/frames/rgbd_frame.h"

namespace kdes::frames {

struct DatasetEntry {
  FrameId id;
  FramePaths paths;
};

struct DatasetFilter {
  std::vector<std::string> categories;  ///< empty = all
  std::vector<std::string> instances;   ///< instance names ("apple_1"); empty = all
  std::vector<int> videos;              ///< empty = all
  int subsample = 1;                    ///< keep every k-th frame of each video (1st, k+1-th, ...)
};

class Dataset {
 public:
  /// Scans `root` recursively, following symlinked folders (each real folder is listed
  /// once: links that loop back to an ancestor or repeat a folder add nothing). Files whose names do not parse are collected in
  /// malformed() rather than failing the scan. Anything named like a frame file is taken
  /// whatever it is (a folder, a dangling link, a pipe in place of a PNG), so loadFrame
  /// reports that frame as bad, naming the path, instead of it vanishing silently.
  /// Throws FrameError(MissingFile) when the root does not exist or is not a directory.
  static Dataset scan(const std::string& root);

  /// The frames that pass the filter, in natural order.
  Dataset filtered(const DatasetFilter& filter) const;

  const std::vector<DatasetEntry>& entries() const { return entries_; }
  const std::vector<std::string>& malformed() const { return malformed_; }
  const std::string& root() const { return root_; }
  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }

  std::vector<std::string> categories() const;  ///< sorted, unique
  std::vector<std::string> instances() const;   ///< natural order, unique

  /// Table of frame counts per category, instance and video, plus totals.
  void printSummary(std::ostream& os) const;

  RGBDFrame load(std::size_t i) const { return loadFrame(entries_[i].paths); }

 private:
  std::string root_;
  std::vector<DatasetEntry> entries_;
  std::vector<std::string> malformed_;
};

/// Natural ("human") string order: digit runs compare numerically.
bool naturalLess(const std::string& a, const std::string& b);

}  // namespace kdes::frames
