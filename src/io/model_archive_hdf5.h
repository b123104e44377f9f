#pragma once
// Internal to the io layer: the HDF5 pieces shared by ModelArchive (in-memory archives and
// load(), model_archive.cpp), ModelArchiveWriter (the one writer, model_archive_writer.cpp)
// and ArchiveReader (archives read entry by entry, archive_reader.cpp), so that all read
// exactly the layout of docs/model_file.md and hash with one definition of the checksums.
// Not installed; not a public API.
#include <H5Cpp.h>

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "kdes/io/archive_reader.h"
#include "kdes/io/model_archive.h"

namespace kdes::io::detail {

/// The serial HDF5 library is not thread-safe: every HDF5 call of kdes holds this lock.
std::mutex& hdf5Mutex();
/// Switches HDF5's automatic error printing off (once per process).
void silenceHdf5();
/// HDF5's error stack after `e`, innermost message last, as one line (the stack is cleared).
std::string hdf5Detail(const H5::Exception& e);

/// Number of values of an entry of this shape (1 for a string's {}).
std::uint64_t elementCount(const std::vector<std::uint64_t>& shape);
/// '/'-separated components of an entry name.
std::vector<std::string> splitName(const std::string& name);

/// The checksum of one format version, fed in pieces: FNV-1a 64 (version 1) or XXH3-64
/// with seed 0 (version 2). Either hashes the concatenation of the pieces, so any split of
/// the bytes (whole payload, row blocks) gives the same digest.
class ArchiveHash {
 public:
  explicit ArchiveHash(int format_version);
  ~ArchiveHash();
  ArchiveHash(ArchiveHash&& other) noexcept;
  ArchiveHash& operator=(ArchiveHash&&) = delete;
  ArchiveHash(const ArchiveHash&) = delete;
  ArchiveHash& operator=(const ArchiveHash&) = delete;
  void update(const void* data, std::size_t n);
  void updateU64(std::uint64_t v) { update(&v, sizeof v); }  ///< little-endian (static_assert)
  std::uint64_t digest() const;

 private:
  int version_;
  std::uint64_t fnv_ = 0xcbf29ce484222325ULL;
  void* xxh_ = nullptr;  ///< XXH3_state_t* (xxhash.h stays out of this header)
};

/// The part of an entry's checksum before its payload, fed into a hash of
/// `format_version`: the name, a 0 byte, the kind name, a 0 byte, each dimension as
/// uint64 little-endian (docs/model_file.md). Feed the payload bytes, then digest().
ArchiveHash entryChecksumPrefix(const std::string& name, ModelArchive::EntryKind kind,
                                const std::vector<std::uint64_t>& shape, int format_version);
/// The root checksum over (name, entry checksum) pairs in byte-wise sorted name order.
std::uint64_t rootChecksumOf(const std::vector<std::pair<std::string, std::uint64_t>>& sorted,
                             int format_version);

// ---- Reading (archive_reader.cpp), shared by ModelArchive::load and ArchiveReader ----
// The caller holds hdf5Mutex() and turns an H5::Exception into throwUnreadable().

/// An archive file opened for reading, its root attributes checked.
struct OpenedArchive {
  H5::H5File file;
  int version = ModelArchive::kFormatVersion;  ///< the file's format_version
  std::uint64_t root_checksum = 0;
  std::uint64_t entry_count = 0;
};
/// The file exists and is a regular file (Io), has the HDF5 signature (NotModelFile),
/// opens, and its root says format kdes-model (WrongFormat), a version from
/// kMinFormatVersion to kFormatVersion (WrongVersion) and has 'checksum' and 'entry_count' (WrongFormat).
OpenedArchive openArchive(const std::string& path);
using DatasetVisitor = std::function<void(const H5::DataSet& ds, const std::string& name,
                                          const ArchiveReader::EntryInfo& info)>;
/// Every dataset below `group` (entry names `prefix` + ...), in HDF5's order: its kind and
/// checksum attributes (of format `version`), type and rank are checked (WrongFormat),
/// then `visit` is called.
void visitDatasets(const H5::Group& group, const std::string& prefix, const std::string& path, int version,
                   const DatasetVisitor& visit);
/// Reads the payload of the dataset described by `info` and checks it against
/// info.checksum, a hash of format `version` (ChecksumMismatch naming the entry).
ModelArchive::Entry readEntry(const H5::DataSet& ds, const std::string& name,
                              const ArchiveReader::EntryInfo& info, const std::string& path, int version);
/// entry_count against the number of entries, then the root checksum of the (name, entry
/// checksum) pairs in byte-wise sorted name order (ChecksumMismatch).
void checkRoot(const std::string& path,
               const std::vector<std::pair<std::string, std::uint64_t>>& sorted_sums,
               const OpenedArchive& file);
/// ModelFileError(NotModelFile) for an HDF5 failure while reading (truncation, corruption).
[[noreturn]] void throwUnreadable(const std::string& path, const H5::Exception& e);

/// The getters' checks, shared by ModelArchive and ArchiveReader (same messages): an entry
/// of kind `actual` read as `wanted` (a json entry reads as a string) is WrongType; a
/// shape other than rows x cols (< 0: any) is WrongShape.
void checkKind(const std::string& source, const std::string& name, ModelArchive::EntryKind actual,
               ModelArchive::EntryKind wanted);
void checkShape(const std::string& source, const std::string& name,
                const std::vector<std::uint64_t>& shape, long rows, long cols);

}  // namespace kdes::io::detail
