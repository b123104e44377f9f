#pragma once
// ModelArchive: one versioned, self-describing HDF5 file of named entries (float and
// double matrices, int vectors, strings, JSON documents), with an integrity checksum.
//
// Everything a trained recogniser needs (codebooks, G matrices, PCA, scalers, SVMs,
// the descriptor set as JSON, class names, the training protocol) is stored as entries
// of one archive. An entry name is a '/'-separated path ("pooling/depth_gradient/G");
// each path component becomes an HDF5 group, the last one a dataset. The layout is
// documented in docs/model_file.md so the file can be read from h5py or MATLAB.
//
// Integrity: every dataset carries the hash of (path, kind, shape, payload bytes); the
// root carries the hash over all entries in sorted path order plus the entry count. The
// hash is XXH3-64 (attribute "xxh3_64") in format version 2, the version written;
// version 1 files (FNV-1a 64, attribute "fnv1a64") are still read. load() recomputes both, so a flipped byte, a truncated file, a missing
// or extra entry, another format or another version is a ModelFileError naming the
// file and the problem, never a silent wrong answer.
//
// Saving is atomic: the file is written to a temporary name in the same folder, whose
// whole size is reserved before any byte is written (a full disk is a clear error, never
// a half-written file), fsync'ed and renamed over the target, so readers see either the
// old or the new file. save() is io::ModelArchiveWriter (model_archive_writer.h) writing
// every entry whole; the same archive gives the same bytes.
//
// Matrices: putMatrix/getMatrix are templates over any Eigen-like dense matrix type
// (rows(), cols(), operator()(i, j), Scalar float or double), so this header (and the io
// layer) does not depend on Eigen; callers use getMatrix<Eigen::MatrixXf>("name").
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace kdes::io {

/// \brief A model file (or an entry of it) that cannot be used. what() names the file (or
/// "<in-memory archive>") and the problem.
class ModelFileError : public std::runtime_error {
 public:
  /// \brief What is wrong with the file or entry.
  enum class Kind {
    Io,                ///< cannot create, write, rename or open the file
    NotModelFile,      ///< not an HDF5 file, or truncated/corrupted beyond HDF5's repair
    WrongFormat,       ///< an HDF5 file, but not a kdes model file
    WrongVersion,      ///< a kdes model file of a version this build cannot read
    ChecksumMismatch,  ///< payload or structure does not match the stored checksums
    MissingEntry,      ///< a required entry is absent
    WrongType,         ///< the entry exists with another kind (matrix vs string, ...)
    WrongShape,        ///< the entry's dimensions are not the expected ones
    BadContent,        ///< well-formed but inconsistent content (e.g. a JSON parse error)
  };
  /// \brief Creates the error; what() becomes "<file>: <problem>".
  /// \param kind what is wrong.
  /// \param file the file's path, or "<in-memory archive>".
  /// \param problem human-readable description.
  ModelFileError(Kind kind, std::string file, const std::string& problem)
      : std::runtime_error(file + ": " + problem), kind_(kind), file_(std::move(file)) {}
  /// \brief What is wrong.
  Kind kind() const { return kind_; }
  /// \brief The file's path (or "<in-memory archive>").
  const std::string& file() const { return file_; }

 private:
  Kind kind_;
  std::string file_;
};

/// \brief A versioned, self-describing HDF5 archive of named entries with checksums, held
/// in memory (see the header comment).
class ModelArchive {
 public:
  /// \brief Value of the root attribute "format".
  static constexpr const char* kFormatName = "kdes-model";
  /// \brief Value of the root attribute "format_version" written by this build; load() accepts
  /// kMinFormatVersion..kFormatVersion (bump it when the layout changes incompatibly).
  /// Version 2: XXH3-64 checksums; version 1: FNV-1a 64 (same layout otherwise).
  static constexpr int kFormatVersion = 2;
  /// \brief Oldest format version load() reads.
  static constexpr int kMinFormatVersion = 1;
  /// \brief Name of the per-dataset checksum attribute of a format version.
  /// \return "fnv1a64" for 1, "xxh3_64" for 2.
  /// \throws std::invalid_argument for a version this build does not know.
  static const char* checksumAttribute(int format_version);

  /// \brief What an entry holds: float / double matrix, int32 vector, string, JSON text.
  enum class EntryKind { MatrixF32, MatrixF64, VectorI32, String, Json };
  /// \brief The dataset attribute "kind" of an entry kind.
  /// \return "matrix_f32", "matrix_f64", "vector_i32", "string", "json" ("?" for a value
  /// outside the enum).
  static const char* kindName(EntryKind kind);

  /// \brief An empty in-memory archive (source() "<in-memory archive>").
  ModelArchive() = default;

  // ---- writing (in memory; save() writes the whole archive at once) ----
  // Names: non-empty '/'-separated components of [A-Za-z0-9_.-]; an existing entry of
  // the same name is replaced; a name cannot be both an entry and a group of entries.
  /// \brief Stores a float (matrix_f32) or double (matrix_f64) matrix, copied row-major.
  /// \tparam Matrix any Eigen-like dense matrix type with Scalar float or double.
  /// \throws std::invalid_argument for an invalid name or a name / group clash.
  template <typename Matrix>
  void putMatrix(const std::string& name, const Matrix& m);
  /// \brief Stores a matrix_f32 entry.
  /// \param data holds rows x cols values in row-major order (as stored in the file).
  /// \throws std::invalid_argument when data.size() != rows * cols, for an invalid name
  /// or a name / group clash.
  void putMatrixRowMajor(const std::string& name, std::size_t rows, std::size_t cols,
                         std::vector<float> data);
  /// \brief Stores a matrix_f64 entry; as the float overload.
  /// \throws std::invalid_argument as the float overload.
  void putMatrixRowMajor(const std::string& name, std::size_t rows, std::size_t cols,
                         std::vector<double> data);
  /// \brief Stores a vector_i32 entry.
  /// \throws std::invalid_argument for an invalid name or a name / group clash.
  void putInts(const std::string& name, const std::vector<int>& v);
  /// \brief Stores a string entry.
  /// \throws std::invalid_argument when `s` contains a NUL byte, for an invalid name or a
  /// name / group clash.
  void putString(const std::string& name, const std::string& s);
  /// \brief Stores a list of strings.
  /// \throws std::invalid_argument for an invalid name or a name / group clash.
  void putStrings(const std::string& name, const std::vector<std::string>& v);  ///< as JSON array
  /// \brief Stores a json entry (the dumped text of `j`).
  /// \throws std::invalid_argument for an invalid name or a name / group clash.
  void putJson(const std::string& name, const nlohmann::json& j);
  /// \brief Stores a scalar.
  /// \throws std::invalid_argument for an invalid name or a name / group clash.
  void putScalar(const std::string& name, double value);  ///< a 1 x 1 double matrix

  // ---- reading (throw ModelFileError MissingEntry / WrongType / WrongShape) ----
  /// \brief Whether the archive has the entry `name`.
  bool contains(const std::string& name) const { return entries_.count(name) != 0; }
  /// \brief The kind of entry `name`.
  /// \throws ModelFileError MissingEntry when absent.
  EntryKind kind(const std::string& name) const;
  /// \brief Entry names that start with `prefix` (all when empty), sorted.
  std::vector<std::string> names(const std::string& prefix = "") const;
  /// \brief A group (prefix + '/') holds at least one entry.
  bool containsGroup(const std::string& group) const;

  /// \brief The matrix entry `name` as a Matrix.
  ///
  /// rows / cols < 0: any; otherwise the entry must have exactly that many. The entry's
  /// kind must match Matrix::Scalar (float: matrix_f32, double: matrix_f64).
  /// \throws ModelFileError MissingEntry, WrongType, WrongShape.
  template <typename Matrix>
  Matrix getMatrix(const std::string& name, long rows = -1, long cols = -1) const;
  /// \brief The vector_i32 entry `name`; size < 0: any length, else exactly `size`.
  /// \throws ModelFileError MissingEntry, WrongType, WrongShape.
  std::vector<int> getInts(const std::string& name, long size = -1) const;
  /// \brief The string entry `name` (a reference into the archive).
  /// \throws ModelFileError MissingEntry, WrongType.
  const std::string& getString(const std::string& name) const;
  /// \brief The entry `name` as stored by putStrings() (a JSON array of strings).
  /// \throws ModelFileError MissingEntry, WrongType; BadContent when it is not valid JSON
  /// or not an array of strings.
  std::vector<std::string> getStrings(const std::string& name) const;
  /// \brief The json entry `name`, parsed.
  /// \throws ModelFileError MissingEntry, WrongType; BadContent when it is not valid JSON.
  nlohmann::json getJson(const std::string& name) const;
  /// \brief The 1 x 1 matrix_f64 entry `name`, as stored by putScalar().
  /// \throws ModelFileError MissingEntry, WrongType, WrongShape.
  double getScalar(const std::string& name) const;

  /// \brief Removes the entry `name` (nothing happens when absent).
  void remove(const std::string& name) { entries_.erase(name); }
  /// \brief Number of entries.
  std::size_t size() const { return entries_.size(); }

  // ---- files ----
  /// \brief Atomic save (temp file in the same folder, its size reserved first, fsync, rename) by
  /// io::ModelArchiveWriter, without a copy of the entries.
  /// \param path the target file.
  /// \throws ModelFileError(Io)
  /// naming the file, e.g. "... write failed: No space left on device (reserving ...)".
  void save(const std::string& path) const;
  /// \brief Loads and validates format, version, structure and checksums.
  ///
  /// Reads every entry: for
  /// a few entries of a large file, use io::ArchiveReader (archive_reader.h).
  /// \param path the model file.
  /// \return the archive, with source() = path and the file's format version.
  /// \throws ModelFileError naming the file: Io (missing or not a regular file),
  /// NotModelFile, WrongFormat, WrongVersion, ChecksumMismatch.
  static ModelArchive load(const std::string& path);

  /// \brief Where this archive was loaded from ("<in-memory archive>" otherwise); used in errors.
  const std::string& source() const { return source_; }
  /// \brief The format version of the file it was loaded from (kFormatVersion otherwise); save()
  /// always writes kFormatVersion.
  int formatVersion() const { return version_; }

  /// \brief FNV-1a 64 of a byte range continuing from `hash` (offset basis by default).
  /// \param data the bytes.
  /// \param n number of bytes.
  /// \param hash the running hash.
  /// \return the updated hash.
  static std::uint64_t fnv1a64(const void* data, std::size_t n,
                               std::uint64_t hash = 0xcbf29ce484222325ULL);

  /// \brief One stored value. Matrices are kept row-major (as stored in the file: shape rows x cols).
  struct Entry {
    /// \brief What the entry holds; selects the member that holds the payload.
    EntryKind kind = EntryKind::String;
    std::vector<std::uint64_t>
        shape;  ///< {rows, cols} for matrices, {n} for vectors, {} for strings
    /// \brief Payload of a MatrixF32 entry (row-major).
    std::vector<float> f32;
    /// \brief Payload of a MatrixF64 entry (row-major).
    std::vector<double> f64;
    /// \brief Payload of a VectorI32 entry.
    std::vector<std::int32_t> i32;
    /// \brief Payload of a String or Json entry.
    std::string text;
  };
  /// \brief Hash of one entry as documented in docs/model_file.md, with the hash of
  /// `format_version` (default: the version this build writes).
  /// \return the checksum stored in the dataset's checksum attribute.
  /// \throws std::invalid_argument for a format version without a checksum.
  static std::uint64_t entryChecksum(const std::string& name, const Entry& e,
                                     int format_version = kFormatVersion);
  /// \brief The entry `name` as a matrix of `kind`, its shape checked against rows/cols (< 0: any).
  /// \throws ModelFileError MissingEntry, WrongType, WrongShape.
  const Entry& matrixEntry(const std::string& name, EntryKind kind, long rows, long cols) const;

 private:
  friend class ArchiveReader;        // builds archives of the entries it reads
  friend class ModelArchiveWriter;  // writes the entries without copying them
  const Entry& entry(const std::string& name, EntryKind kind) const;
  void put(const std::string& name, Entry e);
  [[noreturn]] void fail(ModelFileError::Kind kind, const std::string& problem) const;

  std::map<std::string, Entry> entries_;
  std::string source_ = "<in-memory archive>";
  int version_ = kFormatVersion;
};

template <typename Matrix>
void ModelArchive::putMatrix(const std::string& name, const Matrix& m) {
  using S = std::decay_t<typename Matrix::Scalar>;
  static_assert(std::is_same_v<S, float> || std::is_same_v<S, double>,
                "float or double matrices only");
  const auto rows = static_cast<std::size_t>(m.rows()), cols = static_cast<std::size_t>(m.cols());
  std::vector<S> data(rows * cols);
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j)
      data[i * cols + j] = m(static_cast<long>(i), static_cast<long>(j));
  putMatrixRowMajor(name, rows, cols, std::move(data));
}

template <typename Matrix>
Matrix ModelArchive::getMatrix(const std::string& name, long rows, long cols) const {
  using S = typename Matrix::Scalar;
  static_assert(std::is_same_v<S, float> || std::is_same_v<S, double>,
                "float or double matrices only");
  const Entry& e = matrixEntry(
      name, std::is_same_v<S, float> ? EntryKind::MatrixF32 : EntryKind::MatrixF64, rows, cols);
  const S* data;
  if constexpr (std::is_same_v<S, float>)
    data = e.f32.data();
  else
    data = e.f64.data();
  const auto r = static_cast<long>(e.shape[0]), c = static_cast<long>(e.shape[1]);
  Matrix m(r, c);
  for (long i = 0; i < r; ++i)
    for (long j = 0; j < c; ++j) m(i, j) = data[i * c + j];
  return m;
}

}  // namespace kdes::io
