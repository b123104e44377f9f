#pragma once
// ModelArchiveWriter: the one writer of kdes archives (docs/model_file.md). Its large
// matrices never have to be whole in memory: the caller hands their rows over in blocks, in
// any order. ModelArchive::save is this writer with every entry written whole.
//
// Use it for stores that would not fit in memory twice, e.g. kdes_extract's final merge:
//
//   ModelArchiveWriter w("out/features.h5");
//   w.put(metadata);                                  // small entries, written whole
//   w.declareMatrix("features/depth-gradient", n, 14000);
//   w.open();                                         // creates and reserves the file
//   w.writeRows("features/depth-gradient", first_row, count, rows);  // any order
//   w.commit();                                       // checksums, fsync, rename
//
// How it stays safe on a full disk. libhdf5 1.10 does not survive a failed write() on a
// real file (closing it afterwards segfaults, docs/reliability.md Findings 1), so HDF5 must
// never see one. open() therefore first lays the file out in memory (the same HDF5 calls
// with each matrix only allocated, not written) for the exact size it takes on disk, and
// reserves that size with posix_fallocate on the temporary `.<name>.tmp.XXXXXX` in the
// target's folder before HDF5 writes any byte. A full disk or a file-size limit is then a
// ModelFileError (kind Io) naming the file ("... No space left on device" / "File too
// large") before any data is written; every later write lands inside the reserved space.
// commit() reads every streamed matrix back in blocks to compute its checksum (rows may
// arrive in any order; this also reads the written data once), writes the checksums,
// closes the file, cuts it to HDF5's end of allocation, fsyncs, renames it over the target
// and fsyncs the folder. Readers see the old file or the new one, never a partial one. Any
// error, or destruction without commit(), removes the temporary; a killed process leaves
// it behind (hidden), and removeStaleTemporaries() deletes those that no live writer
// holds (each writer keeps an open-file-description lock on its temporary).
//
// Memory: the small entries (put() copies them, putReferenced() does not), one bit per
// streamed row, and a 4 MiB read-back buffer. The same content gives the same bytes.
// Not thread-safe (one writer per thread); HDF5 calls are serialised with ModelArchive's.
#include <cstdint>
#include <memory>
#include <string>

#include "kdes/io/model_archive.h"

namespace kdes::io {

/// \brief Writer of a kdes archive whose large matrices are streamed in row blocks
/// (see the header comment). Not thread-safe.
class ModelArchiveWriter {
 public:
  /// \brief A writer of the archive `path`. Nothing is created until open().
  explicit ModelArchiveWriter(std::string path);
  /// \brief Without a successful commit(): the temporary is removed, the target is untouched.
  ~ModelArchiveWriter();
  /// \brief Not copyable.
  ModelArchiveWriter(const ModelArchiveWriter&) = delete;
  /// \brief Not copyable.
  ModelArchiveWriter& operator=(const ModelArchiveWriter&) = delete;

  // ---- before open() ----
  /// \brief Every entry of `small` becomes an entry of the file, written whole by open() (from a
  /// copy taken now).
  /// \throws std::invalid_argument for a name that breaks ModelArchive's rules (names follow
  /// ModelArchive's rules) or one already declared or put.
  /// \throws std::logic_error after open().
  void put(const ModelArchive& small);
  /// \brief As put(), but open() writes the entries from `small` itself (no copy): `small` must
  /// stay alive and unchanged until open() returns.
  /// \throws std::invalid_argument as put().
  /// \throws std::logic_error after open().
  void putReferenced(const ModelArchive& small);
  /// \brief A matrix_f32 (kind MatrixF32) or matrix_f64 (MatrixF64) entry of rows x cols whose
  /// rows are written later with writeRows.
  /// \throws std::invalid_argument for another kind, a name that breaks ModelArchive's rules
  /// (names follow ModelArchive's rules) or a name already declared or put.
  /// \throws std::logic_error after open().
  void declareMatrix(const std::string& name, ModelArchive::EntryKind kind, std::size_t rows,
                     std::size_t cols);

  /// \brief Creates the temporary file, reserves its size, creates every entry and writes the
  /// small ones.
  /// \throws ModelFileError (Io) naming the target, e.g. on a full disk.
  /// \throws std::logic_error when already open.
  void open();

  // ---- after open() ----
  /// \brief Writes rows first_row .. first_row + count - 1 of a declared matrix_f32.
  ///
  /// Any order; a row written twice keeps the last values.
  /// \param name the declared matrix.
  /// \param first_row first row written.
  /// \param count number of rows.
  /// \param rows row-major (count x cols values).
  /// \throws std::invalid_argument for an unknown name, another scalar type or rows out of range.
  /// \throws std::logic_error when the writer is not open.
  /// \throws ModelFileError (Io) when HDF5 fails to write (the temporary is removed).
  void writeRows(const std::string& name, std::size_t first_row, std::size_t count,
                 const float* rows);
  /// \brief The same for a declared matrix_f64.
  /// \throws std::invalid_argument, std::logic_error, ModelFileError as the float overload.
  void writeRows(const std::string& name, std::size_t first_row, std::size_t count,
                 const double* rows);

  /// \brief Checksums, then the file replaces the target atomically.
  /// \throws std::logic_error when not open, or when a row of a declared matrix was never
  /// written (every row of every declared
  /// matrix must have been written; the message names the entry and the row).
  /// \throws ModelFileError (Io) naming the target when writing, cutting, fsync or rename
  /// fails (the temporary is removed).
  void commit();
  /// \brief Gives up: the temporary is removed (also done by the destructor). Never throws.
  void abort() noexcept;

  /// \brief The target file's path.
  const std::string& path() const { return path_; }
  /// \brief Bytes reserved for the file by open() (0 before); the final file is at most this big.
  std::uint64_t reservedBytes() const;

  /// \brief Removes the hidden temporaries `.<name>.tmp.*` of `path` left by killed writers (the
  /// ones no live ModelArchiveWriter holds).
  /// \param path the target file whose temporaries are looked for.
  /// \return how many were removed.
  static int removeStaleTemporaries(const std::string& path);

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kdes::io
