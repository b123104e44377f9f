#pragma once
// A resumable, shardable batch run that turns the frames of a dataset into a feature
// store (what kdes_extract does after the codebooks exist).
//
// Output folder layout:
//   <out>/parts/part-<first>-<count>.h5   completed batches (feature stores, atomic)
//   <out>/features.h5                     the merged store, written once every frame of the
//                                         dataset (all shards) is in a part
//   <out>/parts/.merge.lock               the merge lock (a one-line note; fcntl OFD lock)
// Selection: the merged store holds exactly the frames of `dataset` (the run's
// selection); parts of frames outside it stay in parts/ as a cache for a later run that
// selects them again, and a features.h5 of another selection is removed when the run
// starts (it no longer describes the folder's selection).
// Resuming: frames already in a part (described or failed) are not recomputed; a killed
// run leaves only complete parts (and at most a hidden temporary file, removed on the
// next start of the same shard). Sharding: shard i of n takes the frames whose position
// in the sorted dataset is i modulo n; any run that finds every frame in a part merges
// them, under the merge lock: of shards finishing at the same moment one writes the
// store and the others find it written (merged, !wrote_store). A starting shard removes
// only its own parts' temporaries (the first frame's position in the name says whose),
// never a part another shard is writing. The merged store is sorted by frame, so it is
// identical for any thread count, batch size, interruption pattern or shard split.
#include <Eigen/Core>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "kdes/frames/dataset.h"
#include "kdes/pipeline/feature_store.h"

namespace kdes::pipeline {

/// Object-level features of one frame, by descriptor name. Throws (any std::exception)
/// when the frame cannot be described; the message becomes the recorded reason.
using FrameFeatureFn = std::function<std::map<std::string, Eigen::VectorXf>(const frames::RGBDFrame&)>;

struct ExtractionOptions {
  std::string output_dir;
  int threads = 0;           ///< 0 = all cores; frames of a batch run in parallel
  int shard_index = 0;       ///< this run's shard, 0-based
  int shard_count = 1;
  bool fail_on_error = false;  ///< stop at the first bad frame (after saving completed frames)
  int batch_size = 32;       ///< frames per part file
  bool describe = true;      ///< false: describe nothing, only merge (kdes_extract --stage merge)
  bool merge = true;         ///< false: never merge (--stage parts: a separate step merges)
  nlohmann::json config = nlohmann::json::object();  ///< stored in every part and the final store
  /// Progress and messages (stderr by default); `progress_tty` redraws one line.
  std::function<void(const std::string&)> log;
  bool progress_tty = false;
  /// Test hook: called after each part is written with the number of frames done.
  std::function<void(int)> after_part;
};

struct ExtractionSummary {
  int total = 0;            ///< frames of the dataset (all shards)
  int in_shard = 0;         ///< frames of this shard
  int already_done = 0;     ///< of this shard, found in existing parts
  int computed = 0;         ///< described in this run
  int failed = 0;           ///< failed in this run (recorded with their reason)
  int failed_total = 0;     ///< failures recorded in the final store (when merged)
  int missing = 0;          ///< frames of the dataset in no part yet (when a merge was tried)
  bool stopped_on_error = false;
  bool merged = false;      ///< features.h5 complete (every frame of every shard present)
  bool wrote_store = false; ///< written by this run (false: by another shard while this one ran)
  std::string store_path;
  double seconds = 0;
};

/// Runs (or resumes) the extraction. Throws std::runtime_error for problems with the
/// output folder (unwritable, written with another configuration).
ExtractionSummary runExtraction(const frames::Dataset& dataset, const FrameFeatureFn& features,
                                const ExtractionOptions& options);

/// Removes the text exports kdes_extract --export wrote beside an earlier store
/// (<descriptor>.category.libsvm, <descriptor>.instance.libsvm and their .classes) from
/// `output_dir`; returns the removed paths. Called when a new store is merged, so that no
/// export is left out of step with features.h5.
std::vector<std::string> removeStaleExports(const std::string& output_dir);

/// Parses "i/n" (1-based i, as Slurm array indices and GNU parallel's {#} count) into a
/// 0-based index and a count. Throws std::invalid_argument.
void parseShard(const std::string& text, int& index, int& count);

}  // namespace kdes::pipeline
