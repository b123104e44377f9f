#pragma once
// The feature store: object-level features of many frames, one matrix per descriptor,
// with the frames' ids (hence labels) and the frames that could not be described.
//
// On disk it is a kdes archive (io::ModelArchive: HDF5, versioned, checksummed, written
// atomically) with these entries, readable from h5py or MATLAB (docs/feature_store.md):
//   store/kind             "kdes-features"
//   frames/category        JSON array of category names, one per frame (row order)
//   frames/instance, frames/video, frames/frame   int32 vectors: the rest of each frame's id
//   frames/name            JSON array of frame names ("apple_1_1_1"), one per row (stores
//                          written before it existed lack it and stay readable)
//   features/<descriptor>  float32 matrix, n rows (frames) x dim columns
//   failures/frames, failures/reasons   JSON arrays: frames skipped and why
//   config                 JSON: descriptor set and parameters the features were made with
#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kdes/io/archive_reader.h"
#include "kdes/frames/frame_id.h"

namespace kdes::pipeline {

/// \brief Object-level features of many frames in memory, with the frames' ids and failures
/// (the file layout in the header comment). Not synchronised: one writer at a time.
struct FeatureStore {
  std::vector<frames::FrameId> frames;
  /// descriptor name -> dim x n (one column per frame, same order as `frames`).
  std::map<std::string, Eigen::MatrixXf> features;
  std::vector<std::string> failed_frames;   ///< frame names that could not be described
  std::vector<std::string> failure_reasons;  ///< why, same order ("<file>: <problem>")
  nlohmann::json config = nlohmann::json::object();

  /// \brief Number of frames (columns of every matrix).
  std::size_t size() const { return frames.size(); }
  /// \brief Appends one frame; `feats` must hold every descriptor already in the store (or,
  /// for the first frame, defines the descriptors). Throws std::invalid_argument on a
  /// missing descriptor or dimension mismatch.
  void add(const frames::FrameId& id, const std::map<std::string, Eigen::VectorXf>& feats);
  /// \brief Records a frame that could not be described, and why.
  void addFailure(const std::string& frame_name, const std::string& reason);

  /// \brief Sorted into natural frame order, duplicates (same frame id) removed keeping the first.
  void sortFrames();
  /// \brief The frames sortFrames() keeps, as positions in `frames`, in their sorted order
  /// (stable natural order; of several frames with the same id, the first).
  std::vector<int> sortedOrder() const;
  /// \brief Frames of `other` appended (descriptors must match); failures merged.
  void append(const FeatureStore& other);

  /// \brief Atomic save; throws io::ModelFileError naming the file.
  void save(const std::string& path) const;
  /// \brief Every entry of the file but the features/<descriptor> matrices (store/kind, frames/*,
  /// failures/*, config), for writers that stream the features (io::ModelArchiveWriter).
  void putMetadata(io::ModelArchive& archive) const;
  /// \brief The same file as save(), but each descriptor's matrix is released as soon as it is
  /// in the archive being written (the features are empty afterwards): a large merged
  /// store needs about its size in memory (the archive), not twice.
  void saveAndRelease(const std::string& path);
  /// \brief Validates the archive and the store's consistency; throws io::ModelFileError. Reads
  /// the features of `descriptors` only (all when empty), each matrix straight into its
  /// Eigen storage (FeatureStoreReader::load); an unknown name is std::invalid_argument.
  static FeatureStore load(const std::string& path, const std::vector<std::string>& descriptors = {});

  /// \brief libsvm/liblinear text format, one line per frame: "<label index> 1:v1 2:v2 ..."
  /// (1-based feature indices, zeros omitted) over the given descriptors concatenated;
  /// label indices are 1-based positions in `classes` (written alongside as
  /// <path>.classes). Atomic.
  void exportLibsvm(const std::string& path, const std::vector<std::string>& descriptors, bool instance_labels) const;
};

/// \brief A feature store file opened for reading: everything but the feature matrices is read
/// and checked on opening, the matrices of the chosen descriptors on load(). Peak memory
/// is the chosen matrices (HDF5 reads each into its Eigen::MatrixXf, no second copy).
/// What is verified: see io::ArchiveReader (the root checksum and every entry read; a
/// corrupted payload of a descriptor that is not loaded goes unnoticed).
class FeatureStoreReader {
 public:
  /// \brief Opens `path`: the archive (io::ArchiveReader), store/kind, frames, failures, config,
  /// and each features/<descriptor> entry's kind and shape (a row per frame) from its
  /// header. Throws io::ModelFileError naming the file, as FeatureStore::load always did.
  explicit FeatureStoreReader(const std::string& path);

  const std::string& path() const { return archive_.path(); }
  /// \brief The store without features: frames, failures, config.
  const FeatureStore& metadata() const { return metadata_; }
  /// \brief The descriptors the file holds (its features/<name> entries), sorted by name.
  const std::vector<std::string>& descriptors() const { return descriptors_; }
  /// \brief The metadata with the features of `descriptors` (all when empty), each read and
  /// checked against its entry checksum (io::ModelFileError ChecksumMismatch naming the
  /// file and the entry). A name the file does not hold is std::invalid_argument naming it
  /// and listing what the store has, thrown before any matrix is read.
  FeatureStore load(const std::vector<std::string>& descriptors = {}) const;
  /// \brief The dimension of descriptor `d` (its entry's columns).
  /// \throws std::invalid_argument when the file does not hold it.
  Eigen::Index dim(const std::string& d) const;
  /// \brief The frames (store rows) [first, first + count) of descriptor `d` as the columns of
  /// `out` (resized to dim(d) x count), one HDF5 read. Not checked against the entry's
  /// checksum (a part cannot be): call verify() once before trusting row reads.
  /// \throws std::invalid_argument for an unknown descriptor or rows outside the store;
  ///         io::ModelFileError naming the file.
  void readRows(const std::string& d, long first, long count, Eigen::MatrixXf& out) const;
  /// \brief Streams descriptor `d`'s whole entry in reads of `rows_per_read` frames and checks
  /// its checksum (io::ModelFileError ChecksumMismatch naming the file and entry); holds
  /// rows_per_read x dim(d) floats at a time.
  void verify(const std::string& d, long rows_per_read) const;

 private:
  io::ArchiveReader archive_;
  FeatureStore metadata_;
  std::vector<std::string> descriptors_;
};

}  // namespace kdes::pipeline
