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

/// \brief A kdes archive read entry by entry (see above): opening validates the structure
/// and root checksum, each read entry is checked against its checksum.
class ArchiveReader {
 public:
  /// \brief What a dataset's header says about its entry (no payload is read for it).
  struct EntryInfo {
    /// \brief The entry's kind (the dataset attribute "kind").
    ModelArchive::EntryKind kind = ModelArchive::EntryKind::String;
    std::vector<std::uint64_t> shape;  ///< {rows, cols}, {n} or {} as in ModelArchive::Entry
    std::uint64_t checksum = 0;        ///< the stored checksum attribute ("xxh3_64"; "fnv1a64" in version 1)
  };

  /// \brief Opens and validates `path` (see above), reading no payload.
  /// \param path the archive file; it stays open (read-only) until destruction.
  /// \throws ModelFileError naming the file: Io (missing or not a regular file),
  /// NotModelFile, WrongFormat, WrongVersion, ChecksumMismatch (root checksum).
  explicit ArchiveReader(const std::string& path);
  /// \brief Closes the file.
  ~ArchiveReader();
  /// \brief Takes over `other`'s open file; `other` is left without one.
  ArchiveReader(ArchiveReader&& other) noexcept;
  /// \brief Closes this reader's file and takes over `other`'s.
  ArchiveReader& operator=(ArchiveReader&& other) noexcept;
  /// \brief Not copyable (owns the open file).
  ArchiveReader(const ArchiveReader&) = delete;
  /// \brief Not copyable (owns the open file).
  ArchiveReader& operator=(const ArchiveReader&) = delete;

  /// \brief The file's path, as given to the constructor.
  const std::string& path() const { return path_; }
  /// \brief The file's format version (ModelArchive::kMinFormatVersion..kFormatVersion).
  int formatVersion() const;
  /// \brief Whether the file has the entry `name`.
  bool contains(const std::string& name) const { return entries_.count(name) != 0; }
  /// \brief Entry names that start with `prefix` (all when empty), sorted.
  std::vector<std::string> names(const std::string& prefix = "") const;
  /// \brief The header information of entry `name`.
  /// \throws ModelFileError MissingEntry when absent.
  const EntryInfo& info(const std::string& name) const;
  /// \brief The entry as a matrix of `kind`, its shape checked against rows/cols (< 0: any).
  /// \return the entry's header information.
  /// \throws ModelFileError
  /// MissingEntry, WrongType, WrongShape as ModelArchive::matrixEntry.
  const EntryInfo& matrixInfo(const std::string& name, ModelArchive::EntryKind kind, long rows,
                              long cols) const;

  /// \brief The entries `names`, each read and checked against its checksum, as an archive
  /// whose source() is this file.
  /// \param names entry names; all are looked up before any is read.
  /// \return an in-memory archive of those entries, with this file's format version.
  /// \throws ModelFileError MissingEntry, ChecksumMismatch
  /// naming the entry, NotModelFile when HDF5 cannot read it.
  ModelArchive read(const std::vector<std::string>& names) const;
  /// \brief Reads the matrix_f32 entry `name` of exactly rows x cols into `out`, without an
  /// intermediate copy, and checks its checksum.
  /// \param name the entry.
  /// \param out rows * cols
  /// floats, row-major as stored: the memory of a column-major cols x rows matrix; on any
  /// error `out` holds garbage.
  /// \param rows exact row count.
  /// \param cols exact column count.
  /// \throws std::invalid_argument when rows or cols is negative.
  /// \throws ModelFileError MissingEntry, WrongType, WrongShape, ChecksumMismatch
  /// (NotModelFile when HDF5 cannot read it).
  void readMatrix(const std::string& name, float* out, long rows, long cols) const;
  /// \brief Reads the rows [first, first + count) of the matrix_f32 entry `name` (of exactly
  /// rows x cols) into `out` (count * cols floats, row-major as stored), one HDF5 hyperslab.
  /// A part of an entry cannot be checked against the entry's checksum: a reader of row
  /// blocks calls verifyMatrix() once (a streamed pass) before it trusts them.
  /// \throws std::invalid_argument for a negative shape or a range outside the rows;
  /// ModelFileError MissingEntry, WrongType, WrongShape (NotModelFile when HDF5 cannot read it).
  void readMatrixRows(const std::string& name, long rows, long cols, long first, long count, float* out) const;
  /// \brief Streams the whole matrix_f32 entry `name` (exactly rows x cols) through `buffer`
  /// (rows_per_read * cols floats) in row order and checks its checksum, as readMatrix()
  /// does, holding only rows_per_read rows at a time.
  /// \throws std::invalid_argument for a negative shape or rows_per_read < 1; ModelFileError
  /// as readMatrix() (ChecksumMismatch naming the entry).
  void verifyMatrix(const std::string& name, long rows, long cols, long rows_per_read, float* buffer) const;

 private:
  struct File;  // the open HDF5 file
  std::string path_;
  std::map<std::string, EntryInfo> entries_;
  std::unique_ptr<File> file_;
};

}  // namespace kdes::io
