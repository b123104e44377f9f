#pragma once
// Index of an RGB-D Object Dataset folder: category/instance/<frame files>, or a flat
// folder of frame files. A frame is a stem with a depth file; the index is sorted in
// natural order (apple_2 before apple_10, frame 9 before frame 10).
#include <ostream>
#include <string>
#include <vector>

#include "kdes/frames/rgbd_frame.h"

namespace kdes::frames {

/// \brief One frame of a scanned dataset: its identifier and the paths of its files.
struct DatasetEntry {
  /// \brief The frame's identifier, parsed from its file stem.
  FrameId id;
  /// \brief The frame's files (only the depth file is guaranteed to exist).
  FramePaths paths;
};

/// \brief Which frames Dataset::filtered() keeps; every empty list means "all".
struct DatasetFilter {
  std::vector<std::string> categories;  ///< empty = all
  std::vector<std::string> instances;   ///< instance names ("apple_1"); empty = all
  std::vector<int> videos;              ///< empty = all
  int subsample = 1;                    ///< keep every k-th frame of each video (1st, k+1-th, ...)
};

/// \brief Index of the frames under a dataset folder (category/instance/<frame files> or a
/// flat folder), sorted in natural order.
class Dataset {
 public:
  /// \brief Scans `root` recursively, following symlinked folders (each real folder is listed
  /// once: links that loop back to an ancestor or repeat a folder add nothing).
  ///
  /// Files whose names do not parse are collected in
  /// malformed() rather than failing the scan. Anything named like a frame file is taken
  /// whatever it is (a folder, a dangling link, a pipe in place of a PNG), so loadFrame
  /// reports that frame as bad, naming the path, instead of it vanishing silently.
  /// \param root the dataset folder.
  /// \return the index of every frame found, in natural order.
  /// \throws FrameError MissingFile when the root does not exist; Unreadable when it is
  /// not a directory or cannot be listed.
  static Dataset scan(const std::string& root);

  /// \brief The frames that pass the filter, in natural order.
  /// \param filter categories, instances, videos and subsampling to keep.
  /// \return a Dataset with the same root holding the kept entries.
  Dataset filtered(const DatasetFilter& filter) const;

  /// \brief The frames, in natural order.
  const std::vector<DatasetEntry>& entries() const { return entries_; }
  /// \brief Names of the files whose names did not parse as frame files.
  const std::vector<std::string>& malformed() const { return malformed_; }
  /// \brief The folder that was scanned.
  const std::string& root() const { return root_; }
  /// \brief Number of frames.
  std::size_t size() const { return entries_.size(); }
  /// \brief True when no frame was found (or none passed the filter).
  bool empty() const { return entries_.empty(); }

  /// \brief The category names of the frames.
  std::vector<std::string> categories() const;  ///< sorted, unique
  /// \brief The instance names ("apple_1") of the frames.
  std::vector<std::string> instances() const;   ///< natural order, unique

  /// \brief Table of frame counts per category, instance and video, plus totals.
  /// \param os stream the table is written to.
  void printSummary(std::ostream& os) const;

  /// \brief Loads frame `i` with loadFrame() (no bounds check on `i`).
  /// \param i index into entries().
  /// \return the decoded frame.
  /// \throws FrameError as loadFrame() does.
  RGBDFrame load(std::size_t i) const { return loadFrame(entries_[i].paths); }

 private:
  std::string root_;
  std::vector<DatasetEntry> entries_;
  std::vector<std::string> malformed_;
};

/// \brief Natural ("human") string order: digit runs compare numerically.
/// \return true when `a` sorts before `b` (e.g. "apple_2" before "apple_10").
bool naturalLess(const std::string& a, const std::string& b);

}  // namespace kdes::frames
