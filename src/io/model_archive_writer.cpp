// ModelArchiveWriter: the one writer of kdes archives (see model_archive_writer.h for the
// protocol and docs/model_file.md for the format); ModelArchive::save is a use of it.
//
// Order of operations in open(), chosen so that libhdf5 never sees a failed write():
//   1. The size to reserve (reservationSize). Large files (HDF5's metadata allowance of
//      64 KiB + 16 KiB per entry and group at most 1/16 of the raw bytes; about 1-2 KiB
//      per entry in practice): raw bytes + that allowance. Small files: the exact size,
//      the largest end of allocation of the file laid out in memory first (HDF5's core
//      driver, no backing store, so no disk and no file-size limit: the calls of step 4,
//      but each matrix and vector gets only its first value, which allocates its storage
//      where the whole write does, and no checksum). A small file thus asks a nearly full
//      disk for no more than it takes; the layout's memory is about the file's size.
//   2. mkstemp the temporary, lock it (open file description lock: removeStaleTemporaries
//      leaves it alone), and posix_fallocate that size on it: a full disk or a file-size
//      limit fails here, before HDF5 is involved.
//   3. H5Fcreate on it (sec2 driver; H5F_ACC_TRUNC of the file we hold, which drops the
//      reservation of step 2 but writes nothing: HDF5 keeps new metadata in its cache),
//      then posix_fallocate the size again, now for good. Should this second reservation
//      fail (another process filled the disk in between), HDF5's descriptor is pointed at
//      an anonymous memory file before the file is closed, so the metadata HDF5 writes
//      while closing cannot fail either.
//   4. The root attributes, then the groups and datasets in sorted name order (per
//      dataset: create, allocate by writing it whole or, for a streamed matrix, its first
//      value, "kind", checksum). HDF5's end of allocation is checked against the
//      reservation (and the reservation extended if it were ever short).
// commit() closes the file, opens it again read-only for its end of allocation (HDF5
// verifies the closed file's superblock doing so; closing released unused aggregator
// space, so it can be below the reservation), cuts the file to it, fsyncs and renames.
#include "kdes/io/model_archive_writer.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <list>
#include <map>
#include <stdexcept>
#include <vector>

#include "kdes/io/atomic_file.h"
#include "kdes/version.h"
#include "model_archive_hdf5.h"

namespace kdes::io {
namespace {

namespace fs = std::filesystem;
using Kind = ModelFileError::Kind;
using EK = ModelArchive::EntryKind;
using namespace detail;

constexpr std::uint64_t kMetadataBase = 64 * 1024;
constexpr std::uint64_t kMetadataPerObject = 16 * 1024;
constexpr std::size_t kReadBlockBytes = 4 << 20;

std::string humanBytes(std::uint64_t n) {
  char buf[32];
  if (n < 10 * 1024) std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(n));
  else if (n < 10ull << 20) std::snprintf(buf, sizeof buf, "%.0f KiB", n / 1024.0);
  else if (n < 10ull << 30) std::snprintf(buf, sizeof buf, "%.0f MiB", n / 1048576.0);
  else std::snprintf(buf, sizeof buf, "%.1f GiB", n / 1073741824.0);
  return buf;
}

/// An exclusive open-file-description lock on the whole file (fcntl F_OFD_SETLK): it is
/// tied to this descriptor, conflicts with any other open of the file (also in this
/// process) and vanishes with the process. `wait` false: fails at once when held.
bool lockFile(int fd) {
  struct flock l {};
  l.l_type = F_WRLCK;
  l.l_whence = SEEK_SET;
  l.l_start = 0;
  l.l_len = 0;
#ifdef F_OFD_SETLK
  return ::fcntl(fd, F_OFD_SETLK, &l) == 0;
#else
  return ::fcntl(fd, F_SETLK, &l) == 0;
#endif
}

std::uint64_t elementSize(EK kind) { return kind == EK::MatrixF64 ? 8 : 4; }

std::uint64_t payloadBytes(const ModelArchive::Entry& e) {
  return e.f32.size() * 4 + e.f64.size() * 8 + e.i32.size() * 4 + std::max<std::uint64_t>(e.text.size(), 1);
}

// ---- HDF5 objects of an archive ----
// Strings are fixed-length (never HDF5 variable-length types): variable-length data lives
// in HDF5's global heap, which has no checksum, and a corrupted heap crashes the library.
H5::StrType fixedStringType(std::size_t n) {
  H5::StrType t(H5::PredType::C_S1, std::max<std::size_t>(n, 1));
  t.setStrpad(H5T_STR_NULLPAD);
  t.setCset(H5T_CSET_UTF8);
  return t;
}
void writeStringAttr(H5::H5Object& obj, const char* name, const std::string& value) {
  H5::StrType t = fixedStringType(value.size());
  H5::Attribute a = obj.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
  std::vector<char> buf(t.getSize(), '\0');
  std::copy(value.begin(), value.end(), buf.begin());
  a.write(t, buf.data());
}
template <typename T>
void writeScalarAttr(H5::H5Object& obj, const char* name, const H5::PredType& file_type,
                     const H5::PredType& mem_type, T value) {
  H5::Attribute a = obj.createAttribute(name, file_type, H5::DataSpace(H5S_SCALAR));
  a.write(mem_type, &value);
}

/// Property lists of every kdes archive: HDF5 >= 1.8 object headers (with checksums), no
/// object modification times (the same content gives the same bytes), strong close, no
/// flock by HDF5 (the temporary is ours and holds our lock; flock fails on file systems
/// without it, some NFS and Lustre mounts).
struct ArchivePropertyLists {
  ArchivePropertyLists() {
    fapl.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    fapl.setFcloseDegree(H5F_CLOSE_STRONG);
    H5Pset_file_locking(fapl.getId(), false, true);
    H5Pset_obj_track_times(fcpl.getId(), false);
    H5Pset_obj_track_times(dcpl.getId(), false);
    H5Pset_obj_track_times(gcpl.getId(), false);
  }
  H5::FileAccPropList fapl;
  H5::FileCreatPropList fcpl;
  H5::DSetCreatPropList dcpl;
  H5::PropList gcpl{H5P_GROUP_CREATE};
};

/// format, format_version, writer, entry_count, checksum (0: written by commit()), in this order.
void writeRootAttributes(H5::Group& root, std::uint64_t entry_count) {
  writeStringAttr(root, "format", ModelArchive::kFormatName);
  writeScalarAttr(root, "format_version", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT32,
                  static_cast<std::int32_t>(ModelArchive::kFormatVersion));
  writeStringAttr(root, "writer", std::string("kdes ") + KDES_VERSION_STRING);
  writeScalarAttr(root, "entry_count", H5::PredType::STD_U64LE, H5::PredType::NATIVE_UINT64, entry_count);
  writeScalarAttr(root, "checksum", H5::PredType::STD_U64LE, H5::PredType::NATIVE_UINT64, std::uint64_t{0});
}

/// Opens (creating on first use, in `groups`) the groups of `name` below `root` and returns
/// the parent group of its dataset.
H5::Group parentGroup(H5::Group& root, const std::string& name, std::map<std::string, H5::Group>& groups,
                      const H5::PropList& gcpl) {
  const auto parts = splitName(name);
  H5::Group parent = root;
  std::string prefix;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    prefix += (i ? "/" : "") + parts[i];
    auto it = groups.find(prefix);
    if (it == groups.end()) {
      const hid_t gid = H5Gcreate2(parent.getId(), parts[i].c_str(), H5P_DEFAULT, gcpl.getId(), H5P_DEFAULT);
      if (gid < 0) throw H5::GroupIException("ModelArchiveWriter", "cannot create group '" + prefix + "'");
      it = groups.emplace(prefix, H5::Group(gid)).first;
      // H5::Group(hid_t) takes its own reference; drop the one H5Gcreate2 returned.
      if (H5Iget_ref(gid) > 1) H5Idec_ref(gid);
    }
    parent = it->second;
  }
  return parent;
}

const H5::PredType& fileType(EK kind) {
  return kind == EK::MatrixF32   ? H5::PredType::IEEE_F32LE
         : kind == EK::MatrixF64 ? H5::PredType::IEEE_F64LE
                                 : H5::PredType::STD_I32LE;
}

/// Allocates the (contiguous) storage of a numeric dataset as its whole write would: by
/// writing its first value (0; the real values overwrite it).
void allocateByFirstValue(H5::DataSet& ds, int rank) {
  H5::DataSpace fspace = ds.getSpace();
  const hsize_t start[2] = {0, 0}, one[2] = {1, 1};
  fspace.selectHyperslab(H5S_SELECT_SET, one, start);
  const double zero = 0;
  ds.write(&zero, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(rank, one), fspace);
}

/// The dataset of one whole entry, its payload written (`layout`: only what allocates its
/// storage), with its "kind" and checksum attributes.
H5::DataSet writeEntry(H5::Group& parent, const std::string& leaf, const ModelArchive::Entry& e,
                       std::uint64_t checksum, const H5::DSetCreatPropList& dcpl, bool layout) {
  H5::DataSet ds;
  if (e.kind == EK::String || e.kind == EK::Json) {
    H5::StrType t = fixedStringType(e.text.size());
    ds = parent.createDataSet(leaf, t, H5::DataSpace(H5S_SCALAR), dcpl);
    std::vector<char> buf(t.getSize(), '\0');
    std::copy(e.text.begin(), e.text.end(), buf.begin());
    ds.write(buf.data(), t);
  } else {
    std::vector<hsize_t> dims(e.shape.begin(), e.shape.end());
    ds = parent.createDataSet(leaf, fileType(e.kind), H5::DataSpace(static_cast<int>(dims.size()), dims.data()), dcpl);
    if (elementCount(e.shape) > 0) {
      if (layout)
        allocateByFirstValue(ds, static_cast<int>(dims.size()));
      else if (e.kind == EK::MatrixF32)
        ds.write(e.f32.data(), H5::PredType::NATIVE_FLOAT);
      else if (e.kind == EK::MatrixF64)
        ds.write(e.f64.data(), H5::PredType::NATIVE_DOUBLE);
      else
        ds.write(e.i32.data(), H5::PredType::NATIVE_INT32);
    }
  }
  writeStringAttr(ds, "kind", ModelArchive::kindName(e.kind));
  writeScalarAttr(ds, ModelArchive::checksumAttribute(ModelArchive::kFormatVersion), H5::PredType::STD_U64LE,
                  H5::PredType::NATIVE_UINT64, checksum);
  return ds;
}

/// HDF5's end of allocation of an open file: H5Fget_eoa (sec2 driver; it refuses drivers
/// without SWMR support), else the size of the file's image (core driver: its end of
/// allocation).
haddr_t endOfAllocation(const H5::H5File& file) {
  haddr_t eoa = 0;
  if (H5Fget_eoa(file.getId(), &eoa) >= 0) return eoa;
  H5Eclear2(H5E_DEFAULT);
  const ssize_t image = H5Fget_file_image(file.getId(), nullptr, 0);
  if (image < 0) throw H5::FileIException("ModelArchiveWriter", "neither H5Fget_eoa nor H5Fget_file_image give the end of allocation");
  return static_cast<haddr_t>(image);
}

}  // namespace

struct ModelArchiveWriter::Impl {
  enum class State { Declaring, Open, Committed, Failed };
  struct Streamed {
    EK kind = EK::MatrixF32;
    std::uint64_t rows = 0, cols = 0;
    H5::DataSet ds;
    std::vector<bool> written;
    std::uint64_t missing = 0;
  };

  std::string path;
  State state = State::Declaring;
  ModelArchive names;  // every entry as a 0 x 0 placeholder: ModelArchive's name rules
  std::map<std::string, const ModelArchive::Entry*> small;  // written whole by open()
  std::list<std::map<std::string, ModelArchive::Entry>> copies;  // what put() copied, until open()
  std::map<std::string, Streamed> streamed;
  std::map<std::string, std::uint64_t> sums;  // entry checksums (streamed: at commit)
  std::uint64_t reserved = 0;
  std::string tmp;
  int fd = -1;  // ours, on the temporary: lock, reservation, truncation, fsync
  bool hdf5_open = false;
  std::unique_ptr<H5::H5File> file;
  H5::Group root;
  std::map<std::string, H5::Group> groups;

  [[noreturn]] void fail(Kind kind, const std::string& problem) {
    throw ModelFileError(kind, path, problem);
  }

  void declareName(const std::string& name) {
    if (names.contains(name) || names.containsGroup(name))
      throw std::invalid_argument("ModelArchiveWriter: entry '" + name + "' is declared twice (" + path + ")");
    names.putMatrixRowMajor(name, 0, 0, std::vector<float>{});  // throws on a bad name or a clash
  }

  /// posix_fallocate of `bytes` on our descriptor; "" on success, else why (strerror).
  std::string reserve(std::uint64_t bytes) {
    int rc;
    do rc = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes));
    while (rc == EINTR);
    return rc == 0 ? std::string() : std::string(std::strerror(rc));
  }

  /// HDF5's descriptor of the open file is pointed at an anonymous memory file: whatever
  /// HDF5 still writes (its metadata, at close) cannot fail. For files being discarded.
  void divertHdf5Writes() {
    void* handle = nullptr;
    if (!file || H5Fget_vfd_handle(file->getId(), H5P_DEFAULT, &handle) < 0 || !handle) {
      H5Eclear2(H5E_DEFAULT);
      return;
    }
    const int hfd = *static_cast<int*>(handle);
    const int mem = ::memfd_create("kdes-discarded-archive", MFD_CLOEXEC);
    if (mem < 0) return;
    ::dup2(mem, hfd);
    ::close(mem);
  }

  /// Closes every HDF5 object of the file (errors ignored: the file is being discarded).
  void closeHdf5(bool divert) noexcept {
    if (!hdf5_open) return;
    hdf5_open = false;
    try {
      if (divert) divertHdf5Writes();
      for (auto& [n, s] : streamed) s.ds = H5::DataSet();
      groups.clear();
      root = H5::Group();
      if (file) file->close();
    } catch (...) {
    }
    file.reset();
    H5Eclear2(H5E_DEFAULT);
  }

  void removeTemporary() noexcept {
    if (!tmp.empty()) ::unlink(tmp.c_str());
    tmp.clear();
    if (fd >= 0) ::close(fd);
    fd = -1;
  }

  /// Any failure after open() started: the temporary goes first (so nothing is left even
  /// if closing misbehaved), then HDF5 is closed.
  void discard(bool divert) noexcept {
    if (!tmp.empty()) ::unlink(tmp.c_str());
    tmp.clear();
    {
      std::lock_guard<std::mutex> lock(hdf5Mutex());
      closeHdf5(divert);
    }
    removeTemporary();
    state = State::Failed;
  }

  /// Creates every object of the file in `target` (step 1 or 4 of open()) and returns its root
  /// group. `layout`: step 1, each numeric entry only allocated, no checksums, no datasets
  /// kept. Returns in *peak the largest end of allocation seen after an entry.
  H5::Group createObjects(H5::H5File& target, const ArchivePropertyLists& pl, bool layout, haddr_t* peak) {
    H5::Group top = target.openGroup("/");
    std::map<std::string, H5::Group> local;
    std::map<std::string, H5::Group>& parents = layout ? local : groups;
    const std::vector<std::string> all = names.names();  // sorted
    writeRootAttributes(top, all.size());
    *peak = endOfAllocation(target);
    for (const auto& name : all) {
      H5::Group parent = parentGroup(top, name, parents, pl.gcpl);
      const std::string leaf = splitName(name).back();
      auto it = streamed.find(name);
      if (it == streamed.end()) {
        writeEntry(parent, leaf, *small.at(name), layout ? 0 : sums.at(name), pl.dcpl, layout);
      } else {
        Streamed& s = it->second;
        const hsize_t dims[2] = {s.rows, s.cols};
        H5::DataSet ds = parent.createDataSet(leaf, fileType(s.kind), H5::DataSpace(2, dims), pl.dcpl);
        if (s.rows * s.cols > 0) allocateByFirstValue(ds, 2);
        writeStringAttr(ds, "kind", ModelArchive::kindName(s.kind));
        writeScalarAttr(ds, ModelArchive::checksumAttribute(ModelArchive::kFormatVersion), H5::PredType::STD_U64LE,
                        H5::PredType::NATIVE_UINT64, std::uint64_t{0});
        if (!layout) s.ds = ds;
      }
      *peak = std::max(*peak, endOfAllocation(target));
    }
    return top;
  }

  /// Step 1 of open(): the bytes to reserve for the file. The generous bound (raw bytes +
  /// 64 KiB + 16 KiB per entry and group for HDF5's metadata, about 1-2 KiB each in
  /// practice) when that allowance is at most 1/16 of the raw bytes (large files: nothing
  /// to compute, little waste); else the exact size, the largest end of allocation of the
  /// file laid out in memory (HDF5's core driver, no backing store, no disk: the calls of
  /// step 4 with each numeric entry only allocated), so that a small file asks a nearly
  /// full disk for no more than it takes. "" in *error on success.
  std::uint64_t reservationSize(std::string* error) {
    std::uint64_t raw = 0, objects = 1;
    for (const auto& [name, e] : small) raw += payloadBytes(*e);
    for (const auto& [name, s] : streamed) raw += s.rows * s.cols * elementSize(s.kind);
    for (const auto& name : names.names())
      objects += 1 + static_cast<std::uint64_t>(std::count(name.begin(), name.end(), '/'));  // groups: upper bound
    const std::uint64_t allowance = kMetadataBase + kMetadataPerObject * objects;
    if (allowance <= raw / 16) return raw + allowance;
    haddr_t peak = 0;
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    silenceHdf5();
    try {
      ArchivePropertyLists pl;
      pl.fapl.setCore(static_cast<std::size_t>(std::max<std::uint64_t>((raw + allowance) / 8, 1 << 16)), false);
      H5::H5File layout(fs::path(path).filename().string() + ".layout", H5F_ACC_TRUNC, pl.fcpl, pl.fapl);
      createObjects(layout, pl, true, &peak);
      layout.close();
    } catch (const H5::Exception& e) {
      *error = "cannot lay the file out in memory: " + hdf5Detail(e);
    }
    return peak;
  }

  template <typename T>
  void writeRows(const std::string& name, std::uint64_t first, std::uint64_t count, const T* rows) {
    if (state != State::Open)
      throw std::logic_error("ModelArchiveWriter::writeRows: " + path + " is not open for writing");
    auto it = streamed.find(name);
    if (it == streamed.end())
      throw std::invalid_argument("ModelArchiveWriter::writeRows: " + path + ": '" + name +
                                  "' is not a declared matrix");
    Streamed& s = it->second;
    const EK want = std::is_same_v<T, float> ? EK::MatrixF32 : EK::MatrixF64;
    if (s.kind != want)
      throw std::invalid_argument("ModelArchiveWriter::writeRows: " + path + ": '" + name + "' is a " +
                                  ModelArchive::kindName(s.kind) + ", rows given as " +
                                  ModelArchive::kindName(want));
    if (first > s.rows || count > s.rows - first)
      throw std::invalid_argument("ModelArchiveWriter::writeRows: " + path + ": rows " + std::to_string(first) +
                                  " + " + std::to_string(count) + " of '" + name + "' beyond its " +
                                  std::to_string(s.rows) + " rows");
    if (count == 0 || s.cols == 0) {
      markWritten(s, first, count);
      return;
    }
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    try {
      H5::DataSpace fspace = s.ds.getSpace();
      const hsize_t start[2] = {first, 0}, n[2] = {count, s.cols};
      fspace.selectHyperslab(H5S_SELECT_SET, n, start);
      H5::DataSpace mspace(2, n);
      s.ds.write(rows, want == EK::MatrixF32 ? H5::PredType::NATIVE_FLOAT : H5::PredType::NATIVE_DOUBLE,
                 mspace, fspace);
    } catch (const H5::Exception& e) {
      const std::string detail = hdf5Detail(e);
      if (!tmp.empty()) ::unlink(tmp.c_str());
      tmp.clear();
      closeHdf5(true);
      removeTemporary();
      state = State::Failed;
      fail(Kind::Io, "cannot write rows of entry '" + name + "': " + detail);
    }
    markWritten(s, first, count);
  }

  static void markWritten(Streamed& s, std::uint64_t first, std::uint64_t count) {
    for (std::uint64_t r = first; r < first + count; ++r)
      if (!s.written[r]) {
        s.written[r] = true;
        --s.missing;
      }
  }
};

ModelArchiveWriter::ModelArchiveWriter(std::string path) : path_(std::move(path)), impl_(new Impl) {
  impl_->path = path_;
}

ModelArchiveWriter::~ModelArchiveWriter() { abort(); }

void ModelArchiveWriter::put(const ModelArchive& small) {
  if (impl_->state != Impl::State::Declaring)
    throw std::logic_error("ModelArchiveWriter::put: " + path_ + " is already open");
  for (const auto& [name, e] : small.entries_) impl_->declareName(name);
  impl_->copies.push_back(small.entries_);
  for (const auto& [name, e] : impl_->copies.back()) impl_->small[name] = &e;
}

void ModelArchiveWriter::putReferenced(const ModelArchive& small) {
  if (impl_->state != Impl::State::Declaring)
    throw std::logic_error("ModelArchiveWriter::putReferenced: " + path_ + " is already open");
  for (const auto& [name, e] : small.entries_) {
    impl_->declareName(name);
    impl_->small[name] = &e;
  }
}

void ModelArchiveWriter::declareMatrix(const std::string& name, ModelArchive::EntryKind kind,
                                       std::size_t rows, std::size_t cols) {
  if (impl_->state != Impl::State::Declaring)
    throw std::logic_error("ModelArchiveWriter::declareMatrix: " + path_ + " is already open");
  if (kind != EK::MatrixF32 && kind != EK::MatrixF64)
    throw std::invalid_argument("ModelArchiveWriter::declareMatrix: '" + name +
                                "': only matrix_f32 and matrix_f64 entries are streamed");
  impl_->declareName(name);
  Impl::Streamed s;
  s.kind = kind;
  s.rows = rows;
  s.cols = cols;
  s.written.assign(rows, false);
  s.missing = rows;
  impl_->streamed.emplace(name, std::move(s));
}

std::uint64_t ModelArchiveWriter::reservedBytes() const { return impl_->reserved; }

void ModelArchiveWriter::open() {
  Impl& m = *impl_;
  if (m.state != Impl::State::Declaring)
    throw std::logic_error("ModelArchiveWriter::open: " + path_ + " is already open");
  const fs::path target(path_);
  if (target.filename().empty()) m.fail(Kind::Io, "not a file name");

  // 1. The size to reserve.
  std::string why;
  const std::uint64_t size = m.reservationSize(&why);
  if (!why.empty()) m.fail(Kind::Io, why);

  // 2. The temporary, locked, and a first reservation before HDF5 is involved.
  std::string tmpl = temporaryTemplate(path_);
  m.fd = ::mkostemp(tmpl.data(), O_CLOEXEC);
  if (m.fd < 0) m.fail(Kind::Io, std::string("cannot create a temporary file: ") + std::strerror(errno));
  m.tmp = tmpl;
  m.state = Impl::State::Failed;  // until open() completes
  lockFile(m.fd);
  why = m.reserve(size);
  if (!why.empty()) {
    m.removeTemporary();
    m.fail(Kind::Io, "write failed: " + why + " (reserving " + humanBytes(size) + " for the file)");
  }
  if (::ftruncate(m.fd, 0) != 0) {
    why = std::strerror(errno);
    m.removeTemporary();
    m.fail(Kind::Io, "cannot truncate the temporary file: " + why);
  }
  for (const auto& [name, e] : m.small) m.sums[name] = ModelArchive::entryChecksum(name, *e);

  std::string error;
  bool divert = true;
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    silenceHdf5();
    try {
      ArchivePropertyLists pl;  // sec2 driver (HDF5's default): a file on disk
      m.file = std::make_unique<H5::H5File>(m.tmp, H5F_ACC_TRUNC, pl.fcpl, pl.fapl);
      m.hdf5_open = true;
      // 3. The reservation for good (H5Fcreate truncated the file we hold; it wrote nothing).
      why = m.reserve(size);
      if (!why.empty()) throw std::runtime_error("write failed: " + why + " (reserving " + humanBytes(size) + " for the file)");
      m.reserved = size;
      // 4. Every object, the whole entries with their payloads.
      haddr_t eoa = 0;
      m.root = m.createObjects(*m.file, pl, false, &eoa);
      if (eoa > m.reserved) {  // never expected: the layout is exact, the bound generous
        why = m.reserve(eoa);
        if (!why.empty()) throw std::runtime_error("write failed: " + why + " (reserving " + humanBytes(eoa) + " for the file)");
        m.reserved = eoa;
      }
      divert = false;
    } catch (const H5::Exception& e) {
      error = "cannot create the file: " + hdf5Detail(e);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  m.small.clear();  // written: the entries are not needed any more
  m.copies.clear();
  if (!error.empty()) {
    m.discard(divert || m.reserved == 0);
    m.fail(Kind::Io, error);
  }
  m.state = Impl::State::Open;
}

void ModelArchiveWriter::writeRows(const std::string& name, std::size_t first_row, std::size_t count,
                                   const float* rows) {
  impl_->writeRows(name, first_row, count, rows);
}

void ModelArchiveWriter::writeRows(const std::string& name, std::size_t first_row, std::size_t count,
                                   const double* rows) {
  impl_->writeRows(name, first_row, count, rows);
}

void ModelArchiveWriter::commit() {
  Impl& m = *impl_;
  if (m.state != Impl::State::Open)
    throw std::logic_error("ModelArchiveWriter::commit: " + path_ + " is not open for writing");
  for (const auto& [name, s] : m.streamed)
    if (s.missing > 0) {
      const auto row = std::find(s.written.begin(), s.written.end(), false) - s.written.begin();
      throw std::logic_error("ModelArchiveWriter::commit: " + path_ + ": " + std::to_string(s.missing) +
                             " rows of '" + name + "' were never written (the first is row " +
                             std::to_string(row) + ")");
    }
  std::string error;
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    try {
      // Checksums of the streamed matrices: read back in row order, in blocks.
      std::vector<char> buf;
      for (auto& [name, s] : m.streamed) {
        ArchiveHash h = entryChecksumPrefix(name, s.kind, {s.rows, s.cols}, ModelArchive::kFormatVersion);
        const std::uint64_t row_bytes = s.cols * elementSize(s.kind);
        if (row_bytes > 0 && s.rows > 0) {
          const std::uint64_t block = std::max<std::uint64_t>(1, kReadBlockBytes / row_bytes);
          buf.resize(static_cast<std::size_t>(std::min(block, s.rows) * row_bytes));
          const H5::PredType& type =
              s.kind == EK::MatrixF32 ? H5::PredType::NATIVE_FLOAT : H5::PredType::NATIVE_DOUBLE;
          for (std::uint64_t r = 0; r < s.rows; r += block) {
            const hsize_t n[2] = {std::min(block, s.rows - r), s.cols}, start[2] = {r, 0};
            H5::DataSpace fspace = s.ds.getSpace();
            fspace.selectHyperslab(H5S_SELECT_SET, n, start);
            s.ds.read(buf.data(), type, H5::DataSpace(2, n), fspace);
            h.update(buf.data(), static_cast<std::size_t>(n[0] * row_bytes));
          }
        }
        const std::uint64_t sum = h.digest();
        m.sums[name] = sum;
        H5::Attribute a = s.ds.openAttribute(ModelArchive::checksumAttribute(ModelArchive::kFormatVersion));
        a.write(H5::PredType::NATIVE_UINT64, &sum);
      }
      std::vector<std::pair<std::string, std::uint64_t>> sorted(m.sums.begin(), m.sums.end());
      const std::uint64_t root_sum = rootChecksumOf(sorted, ModelArchive::kFormatVersion);
      m.root.openAttribute("checksum").write(H5::PredType::NATIVE_UINT64, &root_sum);
      for (auto& [n, s] : m.streamed) s.ds = H5::DataSet();
      m.groups.clear();
      m.root = H5::Group();
      m.file->close();  // HDF5 writes its metadata (inside the reservation) and the superblock
      m.file.reset();
      m.hdf5_open = false;
    } catch (const H5::Exception& e) {
      error = "cannot write the file: " + hdf5Detail(e);
    }
  }
  if (!error.empty()) {
    m.discard(true);
    m.fail(Kind::Io, error);
  }

  // The closed file's end of allocation, to cut the reserved space the file does not use:
  // HDF5 reads it from the superblock it wrote (and checks that superblock's checksum).
  auto fail = [&](const std::string& problem) {
    m.removeTemporary();
    m.state = Impl::State::Failed;
    m.fail(Kind::Io, problem);
  };
  haddr_t eoa = 0;
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    try {
      ArchivePropertyLists pl;
      H5::H5File closed(m.tmp, H5F_ACC_RDONLY, H5::FileCreatPropList::DEFAULT, pl.fapl);
      eoa = endOfAllocation(closed);
      closed.close();
    } catch (const H5::Exception& e) {
      error = "cannot read back the written file: " + hdf5Detail(e);
    }
  }
  if (!error.empty()) fail(error);
  struct stat st {};
  if (::fstat(m.fd, &st) != 0 || static_cast<std::uint64_t>(st.st_size) < eoa)
    fail("the file is shorter than HDF5's end of allocation (" + std::to_string(eoa) + " bytes)");
  if (::ftruncate(m.fd, static_cast<off_t>(eoa)) != 0)
    fail(std::string("cannot cut the file to its size: ") + std::strerror(errno));
  ::fchmod(m.fd, 0644);
  if (::fsync(m.fd) != 0) fail(std::string("cannot flush to disk: ") + std::strerror(errno));
  if (::rename(m.tmp.c_str(), path_.c_str()) != 0)
    fail(std::string("cannot rename the temporary file into place: ") + std::strerror(errno));
  m.tmp.clear();
  ::close(m.fd);
  m.fd = -1;
  syncParentFolder(path_);
  m.state = Impl::State::Committed;
}

void ModelArchiveWriter::abort() noexcept {
  Impl& m = *impl_;
  if (m.state == Impl::State::Committed) return;
  // A writer that reserved its space closes normally (HDF5's writes land in the
  // reservation); one whose reservation failed has already been discarded.
  if (!m.tmp.empty() || m.hdf5_open) m.discard(m.reserved == 0);
  m.state = Impl::State::Failed;
}

int ModelArchiveWriter::removeStaleTemporaries(const std::string& path) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string tmpl = fs::path(temporaryTemplate(path)).filename().string();
  const std::string prefix = tmpl.substr(0, tmpl.size() - 6);  // ".<name>.tmp."
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0 || name.size() != prefix.size() + 6) continue;
    const int fd = ::open(it->path().c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    struct stat st {};
    // A live writer holds the lock; a regular file nobody locks is a killed writer's.
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && lockFile(fd) && ::unlink(it->path().c_str()) == 0)
      ++removed;
    ::close(fd);
  }
  return removed;
}

}  // namespace kdes::io
