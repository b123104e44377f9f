// Reading kdes archives: the validation of ModelArchive::load (shared with it, in
// detail::) and ArchiveReader, which reads entries one at a time (see archive_reader.h
// and docs/model_file.md).
#include "kdes/io/archive_reader.h"

#include <H5Cpp.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "model_archive_hdf5.h"

namespace kdes::io {
namespace {

namespace fs = std::filesystem;
using Kind = ModelFileError::Kind;
using EK = ModelArchive::EntryKind;

std::string stripPadding(std::vector<char> buf) {
  std::size_t n = buf.size();
  while (n > 0 && buf[n - 1] == '\0') --n;
  return std::string(buf.data(), n);
}
bool readStringAttr(const H5::H5Object& obj, const char* name, std::string& out) {
  if (!obj.attrExists(name)) return false;
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_STRING || a.getSpace().getSimpleExtentNpoints() != 1) return false;
  H5::StrType t = a.getStrType();
  if (t.isVariableStr()) return false;
  std::vector<char> buf(t.getSize(), '\0');
  a.read(t, buf.data());
  out = stripPadding(std::move(buf));
  return true;
}
bool readU64Attr(const H5::H5Object& obj, const char* name, std::uint64_t& out) {
  if (!obj.attrExists(name)) return false;
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_INTEGER) return false;
  a.read(H5::PredType::NATIVE_UINT64, &out);
  return true;
}
bool readIntAttr(const H5::H5Object& obj, const char* name, long long& out) {
  if (!obj.attrExists(name)) return false;
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_INTEGER) return false;
  a.read(H5::PredType::NATIVE_LLONG, &out);
  return true;
}

[[noreturn]] void fail(const std::string& path, Kind kind, const std::string& problem) {
  throw ModelFileError(kind, path, problem);
}

// The entry's kind, shape and stored checksum, or WrongFormat.
ArchiveReader::EntryInfo describe(const H5::DataSet& ds, const std::string& name,
                                  const std::string& path, int version) {
  std::string kind;
  if (!readStringAttr(ds, "kind", kind))
    fail(path, Kind::WrongFormat, "dataset '" + name + "' has no 'kind' attribute");
  ArchiveReader::EntryInfo info;
  const char* sum_attr = ModelArchive::checksumAttribute(version);
  if (!readU64Attr(ds, sum_attr, info.checksum))
    fail(path, Kind::WrongFormat, "dataset '" + name + "' has no '" + sum_attr + "' attribute");
  H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) space.getSimpleExtentDims(dims.data());
  info.shape.assign(dims.begin(), dims.end());
  const H5T_class_t tclass = ds.getTypeClass();
  const std::size_t tsize = ds.getDataType().getSize();
  auto expect = [&](int want_rank, H5T_class_t want_class, std::size_t want_size) {
    if (rank != want_rank || tclass != want_class || (want_size && tsize != want_size))
      fail(path, Kind::WrongFormat,
           "dataset '" + name + "' of kind '" + kind + "' has the wrong type or rank");
  };
  if (kind == "matrix_f32") {
    expect(2, H5T_FLOAT, 4);
    info.kind = EK::MatrixF32;
  } else if (kind == "matrix_f64") {
    expect(2, H5T_FLOAT, 8);
    info.kind = EK::MatrixF64;
  } else if (kind == "vector_i32") {
    expect(1, H5T_INTEGER, 4);
    info.kind = EK::VectorI32;
  } else if (kind == "string" || kind == "json") {
    expect(0, H5T_STRING, 0);
    info.kind = kind == "string" ? EK::String : EK::Json;
    if (ds.getStrType().isVariableStr())
      fail(path, Kind::WrongFormat, "dataset '" + name + "' is a variable-length string");
  } else {
    fail(path, Kind::WrongFormat, "dataset '" + name + "' has unknown kind '" + kind + "'");
  }
  return info;
}

// Reads the whole numeric dataset into `out`, which holds exactly elementCount(shape)
// values of `mem_type`: the memory dataspace is that shape, so HDF5 refuses (rather than
// overruns) a dataset of any other size.
void readNumeric(const H5::DataSet& ds, void* out, const H5::PredType& mem_type,
                 const std::vector<std::uint64_t>& shape) {
  if (detail::elementCount(shape) == 0) return;
  const std::vector<hsize_t> dims(shape.begin(), shape.end());
  ds.read(out, mem_type, H5::DataSpace(static_cast<int>(dims.size()), dims.data()));
}

void checkSum(const std::string& path, const std::string& name, std::uint64_t computed,
              std::uint64_t stored) {
  if (computed != stored)
    fail(path, Kind::ChecksumMismatch,
         "checksum mismatch in entry '" + name + "' (corrupted file)");
}

}  // namespace

// ------------------------------------------------------------------------------------
// Shared with ModelArchive::load (model_archive_hdf5.h)

namespace detail {

OpenedArchive openArchive(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, Kind::Io, "model file does not exist");
  if (!fs::is_regular_file(path, ec)) fail(path, Kind::Io, "not a regular file");
  const htri_t is_h5 = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  if (is_h5 <= 0)
    fail(path, Kind::NotModelFile,
         "not an HDF5 file (no HDF5 signature; corrupted or not a model file)");
  OpenedArchive out{H5::H5File(path, H5F_ACC_RDONLY)};
  H5::Group root = out.file.openGroup("/");
  std::string format;
  if (!readStringAttr(root, "format", format) || format != ModelArchive::kFormatName)
    fail(path, Kind::WrongFormat,
         "not a kdes model file (root attribute 'format' is '" + format + "', expected '" +
             ModelArchive::kFormatName + "')");
  long long version = 0;
  if (!readIntAttr(root, "format_version", version))
    fail(path, Kind::WrongFormat, "root attribute 'format_version' is missing");
  if (version < ModelArchive::kMinFormatVersion || version > ModelArchive::kFormatVersion)
    fail(path, Kind::WrongVersion,
         "model file format version " + std::to_string(version) +
             " is not supported (this build reads versions " + std::to_string(ModelArchive::kMinFormatVersion) +
             " to " + std::to_string(ModelArchive::kFormatVersion) + ")");
  out.version = static_cast<int>(version);
  if (!readU64Attr(root, "checksum", out.root_checksum) ||
      !readU64Attr(root, "entry_count", out.entry_count))
    fail(path, Kind::WrongFormat, "root attributes 'checksum'/'entry_count' are missing");
  return out;
}

void visitDatasets(const H5::Group& group, const std::string& prefix, const std::string& path, int version,
                   const DatasetVisitor& visit) {
  const hsize_t n = group.getNumObjs();
  for (hsize_t i = 0; i < n; ++i) {
    const std::string child = group.getObjnameByIdx(i);
    const std::string name = prefix.empty() ? child : prefix + "/" + child;
    const H5G_obj_t type = group.getObjTypeByIdx(i);
    if (type == H5G_GROUP) {
      visitDatasets(group.openGroup(child), name, path, version, visit);
    } else if (type == H5G_DATASET) {
      const H5::DataSet ds = group.openDataSet(child);
      visit(ds, name, describe(ds, name, path, version));
    } else {
      fail(path, Kind::WrongFormat, "object '" + name + "' is neither a group nor a dataset");
    }
  }
}

ModelArchive::Entry readEntry(const H5::DataSet& ds, const std::string& name,
                              const ArchiveReader::EntryInfo& info, const std::string& path, int version) {
  ModelArchive::Entry e;
  e.kind = info.kind;
  e.shape = info.shape;
  const auto n = static_cast<std::size_t>(elementCount(info.shape));
  switch (info.kind) {
    case EK::MatrixF32:
      e.f32.resize(n);
      readNumeric(ds, e.f32.data(), H5::PredType::NATIVE_FLOAT, info.shape);
      break;
    case EK::MatrixF64:
      e.f64.resize(n);
      readNumeric(ds, e.f64.data(), H5::PredType::NATIVE_DOUBLE, info.shape);
      break;
    case EK::VectorI32:
      e.i32.resize(n);
      readNumeric(ds, e.i32.data(), H5::PredType::NATIVE_INT32, info.shape);
      break;
    case EK::String:
    case EK::Json: {
      H5::StrType t = ds.getStrType();
      if (t.isVariableStr())
        fail(path, Kind::WrongFormat, "dataset '" + name + "' is a variable-length string");
      std::vector<char> buf(t.getSize(), '\0');
      ds.read(buf.data(), t);
      e.text = stripPadding(std::move(buf));
      break;
    }
  }
  checkSum(path, name, ModelArchive::entryChecksum(name, e, version), info.checksum);
  return e;
}

void checkRoot(const std::string& path,
               const std::vector<std::pair<std::string, std::uint64_t>>& sorted_sums,
               const OpenedArchive& file) {
  if (sorted_sums.size() != file.entry_count)
    fail(path, Kind::ChecksumMismatch,
         "file holds " + std::to_string(sorted_sums.size()) + " entries, its header says " +
             std::to_string(file.entry_count) + " (entries missing or added)");
  if (rootChecksumOf(sorted_sums, file.version) != file.root_checksum)
    fail(path, Kind::ChecksumMismatch,
         "root checksum mismatch (entries renamed, missing or altered)");
}

void throwUnreadable(const std::string& path, const H5::Exception& e) {
  fail(path, Kind::NotModelFile,
       "cannot read as an HDF5 model file (truncated or corrupted?): " + hdf5Detail(e));
}

}  // namespace detail

// ------------------------------------------------------------------------------------
// ArchiveReader

struct ArchiveReader::File {
  H5::H5File file;
  int version;  ///< the file's format version (its checksum)
};

ArchiveReader::ArchiveReader(const std::string& path) : path_(path) {
  std::lock_guard<std::mutex> lock(detail::hdf5Mutex());
  detail::silenceHdf5();
  std::unique_ptr<File> file;  // destroyed under the lock
  try {
    detail::OpenedArchive opened = detail::openArchive(path);
    detail::visitDatasets(opened.file.openGroup("/"), "", path, opened.version,
                          [&](const H5::DataSet&, const std::string& name, const EntryInfo& info) {
                            entries_.emplace(name, info);
                          });
    // Unread entries count with their stored checksums; each entry read later is
    // checked against the same stored value, so a verified root covers what is read.
    std::vector<std::pair<std::string, std::uint64_t>> sums;
    sums.reserve(entries_.size());
    for (const auto& [name, info] : entries_) sums.emplace_back(name, info.checksum);
    detail::checkRoot(path, sums, opened);
    file = std::make_unique<File>(File{opened.file, opened.version});
  } catch (const H5::Exception& e) {
    detail::throwUnreadable(path, e);
  }
  file_ = std::move(file);
}

ArchiveReader::~ArchiveReader() {
  if (!file_) return;
  std::lock_guard<std::mutex> lock(detail::hdf5Mutex());
  file_.reset();
}

ArchiveReader::ArchiveReader(ArchiveReader&& other) noexcept = default;

ArchiveReader& ArchiveReader::operator=(ArchiveReader&& other) noexcept {
  if (this != &other) {
    if (file_) {
      std::lock_guard<std::mutex> lock(detail::hdf5Mutex());
      file_.reset();
    }
    path_ = std::move(other.path_);
    entries_ = std::move(other.entries_);
    file_ = std::move(other.file_);
  }
  return *this;
}

std::vector<std::string> ArchiveReader::names(const std::string& prefix) const {
  std::vector<std::string> out;
  for (auto it = entries_.lower_bound(prefix);
       it != entries_.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it)
    out.push_back(it->first);
  return out;
}

const ArchiveReader::EntryInfo& ArchiveReader::info(const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) fail(path_, Kind::MissingEntry, "missing entry '" + name + "'");
  return it->second;
}

const ArchiveReader::EntryInfo& ArchiveReader::matrixInfo(const std::string& name,
                                                          ModelArchive::EntryKind kind, long rows,
                                                          long cols) const {
  const EntryInfo& e = info(name);
  detail::checkKind(path_, name, e.kind, kind);
  detail::checkShape(path_, name, e.shape, rows, cols);
  return e;
}

ModelArchive ArchiveReader::read(const std::vector<std::string>& names) const {
  ModelArchive out;
  out.source_ = path_;
  out.version_ = file_->version;
  for (const auto& name : names) info(name);  // MissingEntry before any read
  std::lock_guard<std::mutex> lock(detail::hdf5Mutex());
  try {
    for (const auto& name : names)
      out.entries_[name] =
          detail::readEntry(file_->file.openDataSet(name), name, info(name), path_, file_->version);
  } catch (const H5::Exception& e) {
    detail::throwUnreadable(path_, e);
  }
  return out;
}

int ArchiveReader::formatVersion() const { return file_->version; }

void ArchiveReader::readMatrix(const std::string& name, float* out, long rows, long cols) const {
  if (rows < 0 || cols < 0)
    throw std::invalid_argument("ArchiveReader::readMatrix: '" + name + "' needs its exact shape");
  const EntryInfo& e = matrixInfo(name, EK::MatrixF32, rows, cols);
  const std::size_t bytes =
      static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * sizeof(float);
  {
    std::lock_guard<std::mutex> lock(detail::hdf5Mutex());
    try {
      readNumeric(file_->file.openDataSet(name), out, H5::PredType::NATIVE_FLOAT, e.shape);
    } catch (const H5::Exception& ex) {
      detail::throwUnreadable(path_, ex);
    }
  }
  detail::ArchiveHash h = detail::entryChecksumPrefix(name, e.kind, e.shape, file_->version);
  h.update(out, bytes);
  checkSum(path_, name, h.digest(), e.checksum);
}

void ArchiveReader::readMatrixRows(const std::string& name, long rows, long cols, long first, long count,
                                   float* out) const {
  if (rows < 0 || cols < 0)
    throw std::invalid_argument("ArchiveReader::readMatrixRows: '" + name + "' needs its exact shape");
  if (first < 0 || count < 0 || first + count > rows)
    throw std::invalid_argument("ArchiveReader::readMatrixRows: rows " + std::to_string(first) + " + " +
                                std::to_string(count) + " are outside the " + std::to_string(rows) + " rows of '" +
                                name + "'");
  matrixInfo(name, EK::MatrixF32, rows, cols);
  if (count == 0 || cols == 0) return;
  std::lock_guard<std::mutex> lock(detail::hdf5Mutex());
  try {
    const H5::DataSet ds = file_->file.openDataSet(name);
    H5::DataSpace fspace = ds.getSpace();
    const hsize_t start[2] = {static_cast<hsize_t>(first), 0};
    const hsize_t size[2] = {static_cast<hsize_t>(count), static_cast<hsize_t>(cols)};
    fspace.selectHyperslab(H5S_SELECT_SET, size, start);
    ds.read(out, H5::PredType::NATIVE_FLOAT, H5::DataSpace(2, size), fspace);
  } catch (const H5::Exception& ex) {
    detail::throwUnreadable(path_, ex);
  }
}

void ArchiveReader::verifyMatrix(const std::string& name, long rows, long cols, long rows_per_read,
                                 float* buffer) const {
  if (rows < 0 || cols < 0 || rows_per_read < 1)
    throw std::invalid_argument("ArchiveReader::verifyMatrix: '" + name + "' needs its exact shape and a buffer");
  const EntryInfo& e = matrixInfo(name, EK::MatrixF32, rows, cols);
  detail::ArchiveHash h = detail::entryChecksumPrefix(name, e.kind, e.shape, file_->version);
  for (long first = 0; first < rows; first += rows_per_read) {
    const long count = std::min(rows_per_read, rows - first);
    readMatrixRows(name, rows, cols, first, count, buffer);
    h.update(buffer, static_cast<std::size_t>(count) * static_cast<std::size_t>(cols) * sizeof(float));
  }
  checkSum(path_, name, h.digest(), e.checksum);
}

}  // namespace kdes::io
