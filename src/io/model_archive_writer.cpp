// ModelArchiveWriter: a kdes archive written to disk row block by row block (see
// model_archive_writer.h for the protocol and docs/model_file.md for the format).
//
// Order of operations in open(), chosen so that libhdf5 never sees a failed write():
//   1. mkstemp the temporary, lock it (open file description lock: removeStaleTemporaries
//      leaves it alone), and posix_fallocate the bound on it: a full disk or a file-size
//      limit fails here, before HDF5 is involved.
//   2. H5Fcreate on it (sec2 driver; H5F_ACC_TRUNC of the file we hold, which drops the
//      reservation of step 1 but writes nothing: HDF5 keeps new metadata in its cache),
//      then posix_fallocate the bound again, now for good. Should this second reservation
//      fail (another process filled the disk in between), HDF5's descriptor is pointed at
//      an anonymous memory file before the file is closed, so the metadata HDF5 writes
//      while closing cannot fail either.
//   3. The groups and datasets in sorted name order, exactly as ModelArchive::save creates
//      them (root attributes first, then per dataset: create, allocate, "kind",
//      checksum); the storage of a streamed matrix is allocated by writing its first value
//      (contiguous layout, no fill value written), so the file's layout is that of an
//      in-memory save of the same content.
// Bound: the exact raw bytes of every entry + 64 KiB + 16 KiB per entry and group for
// HDF5's metadata (object headers, attributes, the superblock, aggregation blocks; about
// 1-2 KiB per entry in practice). After step 3 HDF5's end of allocation is checked
// against the reservation (and the reservation extended if it were ever short).
#include "kdes/io/model_archive_writer.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <vector>

#include "kdes/io/atomic_file.h"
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

/// The in-memory entry `name` of `a`, rebuilt from its public getters.
ModelArchive::Entry entryOf(const ModelArchive& a, const std::string& name) {
  ModelArchive::Entry e;
  e.kind = a.kind(name);
  switch (e.kind) {
    case EK::MatrixF32:
    case EK::MatrixF64:
      e = a.matrixEntry(name, e.kind, -1, -1);
      break;
    case EK::VectorI32: {
      const std::vector<int> v = a.getInts(name);
      e.shape = {static_cast<std::uint64_t>(v.size())};
      e.i32.assign(v.begin(), v.end());
      break;
    }
    case EK::String:
    case EK::Json:
      e.text = a.getString(name);  // a json entry's text as stored
      break;
  }
  return e;
}

std::uint64_t payloadBytes(const ModelArchive::Entry& e) {
  return e.f32.size() * 4 + e.f64.size() * 8 + e.i32.size() * 4 +
         std::max<std::uint64_t>(e.text.size(), 1);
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
  std::map<std::string, ModelArchive::Entry> small;  // written whole by open()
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
  for (const auto& name : small.names()) {
    impl_->declareName(name);
    impl_->small[name] = entryOf(small, name);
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

  // The bound: exact raw bytes plus a generous allowance for HDF5's metadata.
  const std::vector<std::string> all = m.names.names();  // sorted, as ModelArchive::save
  std::uint64_t raw = 0, objects = all.size() + 1;
  for (const auto& name : all) {
    auto it = m.streamed.find(name);
    if (it != m.streamed.end()) {
      raw += it->second.rows * it->second.cols * elementSize(it->second.kind);
    } else {
      const ModelArchive::Entry& e = m.small.at(name);
      raw += payloadBytes(e);
      m.sums[name] = ModelArchive::entryChecksum(name, e);
    }
    objects += static_cast<std::uint64_t>(std::count(name.begin(), name.end(), '/'));  // groups (upper bound)
  }
  const std::uint64_t bound = raw + kMetadataBase + kMetadataPerObject * objects;

  // 1. The temporary, locked, and a first reservation before HDF5 is involved.
  std::string tmpl = temporaryTemplate(path_);
  m.fd = ::mkostemp(tmpl.data(), O_CLOEXEC);
  if (m.fd < 0) m.fail(Kind::Io, std::string("cannot create a temporary file: ") + std::strerror(errno));
  m.tmp = tmpl;
  m.state = Impl::State::Failed;  // until open() completes
  lockFile(m.fd);
  std::string why = m.reserve(bound);
  if (!why.empty()) {
    m.removeTemporary();
    m.fail(Kind::Io, "write failed: " + why + " (reserving " + humanBytes(bound) + " for the file)");
  }
  if (::ftruncate(m.fd, 0) != 0) {
    why = std::strerror(errno);
    m.removeTemporary();
    m.fail(Kind::Io, "cannot truncate the temporary file: " + why);
  }

  std::string error;
  bool divert = true;
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    silenceHdf5();
    try {
      ArchivePropertyLists pl;  // sec2 driver (HDF5's default): a file on disk
      // No flock by HDF5: the temporary is ours (and holds our lock), and flock fails on
      // file systems without it (some NFS and Lustre mounts), where saves never needed it.
      H5Pset_file_locking(pl.fapl.getId(), false, true);
      m.file = std::make_unique<H5::H5File>(m.tmp, H5F_ACC_TRUNC, pl.fcpl, pl.fapl);
      m.hdf5_open = true;
      // 2. The reservation for good (H5Fcreate truncated the file we hold; it wrote nothing).
      why = m.reserve(bound);
      if (!why.empty()) throw std::runtime_error("write failed: " + why + " (reserving " + humanBytes(bound) + " for the file)");
      m.reserved = bound;
      // 3. Root attributes (checksum written at commit), then every entry in name order.
      m.root = m.file->openGroup("/");
      writeRootAttributes(m.root, all.size(), 0);
      for (const auto& name : all) {
        H5::Group parent = parentGroup(m.root, name, m.groups, pl.gcpl);
        const std::string leaf = splitName(name).back();
        auto it = m.streamed.find(name);
        if (it == m.streamed.end()) {
          writeEntry(parent, leaf, name, m.small.at(name), pl.dcpl);
          m.small.erase(name);  // written: not needed any more
          continue;
        }
        Impl::Streamed& s = it->second;
        const hsize_t dims[2] = {s.rows, s.cols};
        const bool f32 = s.kind == EK::MatrixF32;
        s.ds = parent.createDataSet(leaf, f32 ? H5::PredType::IEEE_F32LE : H5::PredType::IEEE_F64LE,
                                    H5::DataSpace(2, dims), pl.dcpl);
        if (s.rows * s.cols > 0) {
          // Allocate the storage now (where ModelArchive::save's whole write allocates it):
          // write the first value; the caller's rows overwrite it.
          H5::DataSpace fspace = s.ds.getSpace();
          const hsize_t start[2] = {0, 0}, one[2] = {1, 1};
          fspace.selectHyperslab(H5S_SELECT_SET, one, start);
          const double zero = 0;
          s.ds.write(&zero, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, one), fspace);
        }
        writeStringAttr(s.ds, "kind", ModelArchive::kindName(s.kind));
        writeScalarAttr(s.ds, ModelArchive::checksumAttribute(ModelArchive::kFormatVersion),
                        H5::PredType::STD_U64LE, H5::PredType::NATIVE_UINT64, std::uint64_t{0});
      }
      // Everything is allocated now: HDF5's end of allocation must be inside the reservation.
      haddr_t eoa = 0;
      if (H5Fget_eoa(m.file->getId(), &eoa) < 0) throw H5::FileIException("ModelArchiveWriter", "H5Fget_eoa failed");
      if (eoa > bound) {
        const std::uint64_t more = eoa + kMetadataBase;
        why = m.reserve(more);
        if (!why.empty()) throw std::runtime_error("write failed: " + why + " (reserving " + humanBytes(more) + " for the file)");
        m.reserved = more;
      }
      divert = false;
    } catch (const H5::Exception& e) {
      error = "cannot create the file: " + hdf5Detail(e);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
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

  // The closed file's superblock: a clean status flag and a valid checksum (HDF5 rewrites
  // both when it closes a file it wrote), and its end-of-file address, to cut the reserved
  // space the file does not use.
  auto fail = [&](const std::string& problem) {
    m.removeTemporary();
    m.state = Impl::State::Failed;
    m.fail(Kind::Io, problem);
  };
  unsigned char sb[48] = {};
  if (::pread(m.fd, sb, sizeof sb, 0) != static_cast<ssize_t>(sizeof sb))
    fail(std::string("cannot read back the superblock: ") + std::strerror(errno));
  static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::uint64_t eoa = 0;
  std::memcpy(&eoa, sb + kSuperblockEofOffset, 8);
  std::uint32_t stored = 0;
  std::memcpy(&stored, sb + 44, 4);
  if (std::memcmp(sb, sig, 8) != 0 || sb[8] < 2 || sb[9] != 8 || sb[11] != 0 || lookup3(sb, 44) != stored)
    fail("HDF5 left an unexpected superblock (not version 2+, 8-byte addresses, closed, checksummed)");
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
