#pragma once
// ArchiveReader: a kdes archive (docs/model_file.md) read entry by entry, for files too
// large to hold whole (a feature store of many GB of which a run uses one descriptor).
//
// Opening validates what ModelArchive::load validates without reading any payload: the
// file, format and version; every dataset's kind, type and rank; entry_count; and the
// root checksum, computed from the entry checksums stored in the datasets' checksum
// attributes. Each entry that is then read is hashed and compared with its stored
// checksum, exactly as load() does. Together: every byte that is read is verified, and
// any change to the set of entries, their names or their stored checksums fails the
// root checksum. A corrupted payload of an entry that is never read goes unnoticed.
//
// The file stays open (read-only) until the reader is destroyed. Errors are
// io::ModelFileError naming the file, with the messages of ModelArchive::load and of
// ModelArchive's getters.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kdes/io/model_archive.h"

namespace kdes::io {

class ArchiveReader {
 public:
  /// What a dataset's header says about its entry (no payload is read for it).
  struct EntryInfo {
    ModelArchive::EntryKind kind = ModelArchive::EntryKind::String;
    std::vector<std::uint64_t> shape;  ///< {rows, cols}, {n} or {} as in ModelArchive::Entry
    std::uint64_t checksum = 0;        ///< the stored checksum attribute ("xxh3_64"; "fnv1a64" in version 1)
  };

  /// Opens and validates `path` (see above); throws ModelFileError.
  explicit ArchiveReader(const std::string& path);
  ~ArchiveReader();
  ArchiveReader(ArchiveReader&& other) noexcept;
  ArchiveReader& operator=(ArchiveReader&& other) noexcept;
  ArchiveReader(const ArchiveReader&) = delete;
  ArchiveReader& operator=(const ArchiveReader&) = delete;

  const std::string& path() const { return path_; }
  /// The file's format version (ModelArchive::kMinFormatVersion..kFormatVersion).
  int formatVersion() const;
  bool contains(const std::string& name) const { return entries_.count(name) != 0; }
  /// Entry names that start with `prefix` (all when empty), sorted.
  std::vector<std::string> names(const std::string& prefix = "") const;
  /// MissingEntry when absent.
  const EntryInfo& info(const std::string& name) const;
  /// The entry as a matrix of `kind`, its shape checked against rows/cols (< 0: any):
  /// MissingEntry, WrongType, WrongShape as ModelArchive::matrixEntry.
  const EntryInfo& matrixInfo(const std::string& name, ModelArchive::EntryKind kind, long rows,
                              long cols) const;

  /// The entries `names`, each read and checked against its checksum (ChecksumMismatch
  /// naming the entry), as an archive whose source() is this file.
  ModelArchive read(const std::vector<std::string>& names) const;
  /// Reads the matrix_f32 entry `name` of exactly rows x cols into `out` (rows * cols
  /// floats, row-major as stored: the memory of a column-major cols x rows matrix),
  /// without an intermediate copy, and checks its checksum; on any error `out` holds
  /// garbage. MissingEntry, WrongType, WrongShape, ChecksumMismatch.
  void readMatrix(const std::string& name, float* out, long rows, long cols) const;

 private:
  struct File;  // the open HDF5 file
  std::string path_;
  std::map<std::string, EntryInfo> entries_;
  std::unique_ptr<File> file_;
};

}  // namespace kdes::io
