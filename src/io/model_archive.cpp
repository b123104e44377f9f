// ModelArchive: HDF5 model files with checksums and atomic saves (see model_archive.h
// and docs/model_file.md for the layout).
#include "kdes/io/model_archive.h"

#include <H5Cpp.h>
#include <fcntl.h>
#include <xxhash.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "kdes/io/atomic_file.h"
#include "kdes/version.h"
#include "model_archive_hdf5.h"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "model files hash little-endian payload bytes; port the hashing first");

namespace kdes::io {
namespace {

namespace fs = std::filesystem;
using Kind = ModelFileError::Kind;

bool validComponent(const std::string& c) {
  if (c.empty() || c == "." || c == "..") return false;
  for (char ch : c) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '.' || ch == '-';
    if (!ok) return false;
  }
  return true;
}
std::uint32_t rotl32(std::uint32_t x, int k) { return (x << k) | (x >> (32 - k)); }
}  // namespace

// ------------------------------------------------------------------------------------
// Shared with ModelArchiveWriter (model_archive_hdf5.h)

namespace detail {

// The serial HDF5 library is not thread-safe: every file operation holds this lock.
std::mutex& hdf5Mutex() {
  static std::mutex m;
  return m;
}

void silenceHdf5() {
  static std::once_flag once;
  std::call_once(once, [] {
    H5::Exception::dontPrint();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

// HDF5's error stack, innermost message last, as one line ("" when empty).
herr_t collectError(unsigned n, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (err->desc && *err->desc) {
    if (!out->empty()) *out += "; ";
    *out += err->desc;
  }
  (void)n;
  return 0;
}
std::string hdf5Detail(const H5::Exception& e) {
  std::string stack;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collectError, &stack);
  H5Eclear2(H5E_DEFAULT);
  std::string msg = e.getDetailMsg();
  if (!stack.empty()) msg += " (" + stack + ")";
  return msg;
}

std::uint64_t elementCount(const std::vector<std::uint64_t>& shape) {
  std::uint64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

std::vector<std::string> splitName(const std::string& name) {
  std::vector<std::string> parts;
  std::string cur;
  for (char ch : name) {
    if (ch == '/') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  parts.push_back(cur);
  return parts;
}


// ---- HDF5 helpers ----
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
ArchivePropertyLists::ArchivePropertyLists() {
  // Object headers v2 (HDF5 >= 1.8 readers) carry metadata checksums.
  fapl.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  fapl.setFcloseDegree(H5F_CLOSE_STRONG);
  // No object modification times: the same archive gives the same bytes.
  H5Pset_obj_track_times(fcpl.getId(), false);
  H5Pset_obj_track_times(dcpl.getId(), false);
  H5Pset_obj_track_times(gcpl.getId(), false);
}

void writeRootAttributes(H5::Group& root, std::uint64_t entry_count, std::uint64_t root_checksum) {
  writeStringAttr(root, "format", ModelArchive::kFormatName);
  writeScalarAttr(root, "format_version", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT32,
                  static_cast<std::int32_t>(ModelArchive::kFormatVersion));
  writeStringAttr(root, "writer", std::string("kdes ") + KDES_VERSION_STRING);
  writeScalarAttr(root, "entry_count", H5::PredType::STD_U64LE, H5::PredType::NATIVE_UINT64,
                  entry_count);
  writeScalarAttr(root, "checksum", H5::PredType::STD_U64LE, H5::PredType::NATIVE_UINT64,
                  root_checksum);
}

H5::Group parentGroup(H5::Group& root, const std::string& name,
                      std::map<std::string, H5::Group>& groups, const H5::PropList& gcpl) {
  const auto parts = splitName(name);
  H5::Group parent = root;
  std::string prefix;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    prefix += (i ? "/" : "") + parts[i];
    auto it = groups.find(prefix);
    if (it == groups.end()) {
      const hid_t gid =
          H5Gcreate2(parent.getId(), parts[i].c_str(), H5P_DEFAULT, gcpl.getId(), H5P_DEFAULT);
      if (gid < 0) throw H5::GroupIException("ModelArchive", "cannot create group '" + prefix + "'");
      it = groups.emplace(prefix, H5::Group(gid)).first;
      // H5::Group(hid_t) takes its own reference; drop the one H5Gcreate2 returned.
      if (H5Iget_ref(gid) > 1) H5Idec_ref(gid);
    }
    parent = it->second;
  }
  return parent;
}

void writeEntry(H5::Group& parent, const std::string& leaf, const std::string& name,
                const ModelArchive::Entry& e, const H5::DSetCreatPropList& dcpl) {
  using EK = ModelArchive::EntryKind;
  H5::DataSet ds;
  if (e.kind == EK::String || e.kind == EK::Json) {
    H5::StrType t = fixedStringType(e.text.size());
    ds = parent.createDataSet(leaf, t, H5::DataSpace(H5S_SCALAR), dcpl);
    std::vector<char> buf(t.getSize(), '\0');
    std::copy(e.text.begin(), e.text.end(), buf.begin());
    ds.write(buf.data(), t);
  } else {
    std::vector<hsize_t> dims(e.shape.begin(), e.shape.end());
    H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
    const bool any = elementCount(e.shape) > 0;
    if (e.kind == EK::MatrixF32) {
      ds = parent.createDataSet(leaf, H5::PredType::IEEE_F32LE, space, dcpl);
      if (any) ds.write(e.f32.data(), H5::PredType::NATIVE_FLOAT);
    } else if (e.kind == EK::MatrixF64) {
      ds = parent.createDataSet(leaf, H5::PredType::IEEE_F64LE, space, dcpl);
      if (any) ds.write(e.f64.data(), H5::PredType::NATIVE_DOUBLE);
    } else {
      ds = parent.createDataSet(leaf, H5::PredType::STD_I32LE, space, dcpl);
      if (any) ds.write(e.i32.data(), H5::PredType::NATIVE_INT32);
    }
  }
  writeStringAttr(ds, "kind", ModelArchive::kindName(e.kind));
  writeScalarAttr(ds, ModelArchive::checksumAttribute(ModelArchive::kFormatVersion), H5::PredType::STD_U64LE,
                  H5::PredType::NATIVE_UINT64, ModelArchive::entryChecksum(name, e));
}


ArchiveHash::ArchiveHash(int format_version) : version_(format_version) {
  if (format_version == 2) {
    XXH3_state_t* st = XXH3_createState();
    if (!st || XXH3_64bits_reset(st) == XXH_ERROR) {
      XXH3_freeState(st);
      throw std::bad_alloc();
    }
    xxh_ = st;
  } else if (format_version != 1) {
    throw std::invalid_argument("model file format version " + std::to_string(format_version) + " has no checksum here");
  }
}
ArchiveHash::~ArchiveHash() { XXH3_freeState(static_cast<XXH3_state_t*>(xxh_)); }
ArchiveHash::ArchiveHash(ArchiveHash&& other) noexcept
    : version_(other.version_), fnv_(other.fnv_), xxh_(other.xxh_) {
  other.xxh_ = nullptr;
}
void ArchiveHash::update(const void* data, std::size_t n) {
  if (xxh_)
    XXH3_64bits_update(static_cast<XXH3_state_t*>(xxh_), data, n);
  else
    fnv_ = ModelArchive::fnv1a64(data, n, fnv_);
}
std::uint64_t ArchiveHash::digest() const {
  return xxh_ ? XXH3_64bits_digest(static_cast<const XXH3_state_t*>(xxh_)) : fnv_;
}

ArchiveHash entryChecksumPrefix(const std::string& name, ModelArchive::EntryKind kind,
                                const std::vector<std::uint64_t>& shape, int format_version) {
  ArchiveHash h(format_version);
  const char zero = 0;
  h.update(name.data(), name.size());
  h.update(&zero, 1);
  const std::string k = ModelArchive::kindName(kind);
  h.update(k.data(), k.size());
  h.update(&zero, 1);
  for (auto d : shape) h.updateU64(d);
  return h;
}

std::uint64_t rootChecksumOf(const std::vector<std::pair<std::string, std::uint64_t>>& sorted,
                             int format_version) {
  ArchiveHash h(format_version);
  h.update(ModelArchive::kFormatName, std::strlen(ModelArchive::kFormatName));
  for (const auto& [name, sum] : sorted) {
    h.update(name.data(), name.size());
    const char zero = 0;
    h.update(&zero, 1);
    h.updateU64(sum);
  }
  return h.digest();
}

void checkKind(const std::string& source, const std::string& name, ModelArchive::EntryKind actual,
               ModelArchive::EntryKind wanted) {
  using EK = ModelArchive::EntryKind;
  const bool text_ok = wanted == EK::String && actual == EK::Json;
  if (actual != wanted && !text_ok)
    throw ModelFileError(ModelFileError::Kind::WrongType, source,
                         "entry '" + name + "' is a " + ModelArchive::kindName(actual) +
                             ", expected a " + ModelArchive::kindName(wanted));
}

void checkShape(const std::string& source, const std::string& name,
                const std::vector<std::uint64_t>& shape, long rows, long cols) {
  const bool bad = (rows >= 0 && shape[0] != static_cast<std::uint64_t>(rows)) ||
                   (cols >= 0 && shape.size() > 1 && shape[1] != static_cast<std::uint64_t>(cols));
  if (!bad) return;
  std::ostringstream os;
  os << "entry '" << name << "' has shape " << shape[0];
  if (shape.size() > 1) os << " x " << shape[1];
  os << ", expected ";
  os << (rows >= 0 ? std::to_string(rows) : std::string("any"));
  if (shape.size() > 1) os << " x " << (cols >= 0 ? std::to_string(cols) : std::string("any"));
  throw ModelFileError(ModelFileError::Kind::WrongShape, source, os.str());
}

// ---- In-memory file images ----
// Bob Jenkins' lookup3 hash (hashlittle, public domain), byte-wise: HDF5's metadata
// checksum (H5_checksum_metadata = lookup3 with initial value 0).
std::uint32_t lookup3(const unsigned char* k, std::size_t length) {
  std::uint32_t a, b, c;
  a = b = c = 0xdeadbeefu + static_cast<std::uint32_t>(length);
  auto word = [](const unsigned char* p) {
    return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
           (std::uint32_t(p[3]) << 24);
  };
  while (length > 12) {
    a += word(k);
    b += word(k + 4);
    c += word(k + 8);
    a -= c; a ^= rotl32(c, 4);  c += b;
    b -= a; b ^= rotl32(a, 6);  a += c;
    c -= b; c ^= rotl32(b, 8);  b += a;
    a -= c; a ^= rotl32(c, 16); c += b;
    b -= a; b ^= rotl32(a, 19); a += c;
    c -= b; c ^= rotl32(b, 4);  b += a;
    length -= 12;
    k += 12;
  }
  if (length == 0) return c;
  unsigned char tail[12] = {};  // the remaining bytes, zero-padded (same sums as the switch)
  std::memcpy(tail, k, length);
  a += word(tail);
  b += word(tail + 4);
  c += word(tail + 8);
  c ^= b; c -= rotl32(b, 14);
  a ^= c; a -= rotl32(c, 11);
  b ^= a; b -= rotl32(a, 25);
  c ^= b; c -= rotl32(b, 16);
  a ^= c; a -= rotl32(c, 4);
  b ^= a; b -= rotl32(a, 14);
  c ^= b; c -= rotl32(b, 24);
  return c;
}

}  // namespace detail

using namespace detail;

namespace {

// The superblock of a closed file, from the image of an open one. An open file's
// superblock (versions 2 and 3) has the status flag "open for writing" set; HDF5 clears
// it when it closes the file. H5Fget_file_image (libhdf5 1.10.8) clears it in the copy it
// returns but leaves the checksum computed with the flag set, so the image fails
// "incorrect metadata checksum" when opened (the failure of the first in-memory attempt).
// Versions 2 and 3 end with a lookup3 checksum of the bytes before it: signature (8),
// version, size of offsets, size of lengths, flags (1 each), 4 addresses; recompute it.
void closedSuperblock(std::vector<char>& image) {
  auto* u = reinterpret_cast<unsigned char*>(image.data());
  static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (image.size() < 12 || std::memcmp(u, sig, 8) != 0)
    throw H5::FileIException("ModelArchive::save", "file image has no HDF5 superblock at offset 0");
  if (u[8] < 2) return;  // versions 0 and 1 have neither these flags nor a checksum
  u[11] = 0;
  const std::size_t body = 12 + 4 * static_cast<std::size_t>(u[9]);
  if (image.size() < body + 4) throw H5::FileIException("ModelArchive::save", "file image is truncated");
  const std::uint32_t sum = lookup3(u, body);
  for (int i = 0; i < 4; ++i) u[body + i] = static_cast<unsigned char>(sum >> (8 * i));
}

}  // namespace

// ------------------------------------------------------------------------------------

const char* ModelArchive::kindName(EntryKind kind) {
  switch (kind) {
    case EntryKind::MatrixF32:
      return "matrix_f32";
    case EntryKind::MatrixF64:
      return "matrix_f64";
    case EntryKind::VectorI32:
      return "vector_i32";
    case EntryKind::String:
      return "string";
    case EntryKind::Json:
      return "json";
  }
  return "?";
}

std::uint64_t ModelArchive::fnv1a64(const void* data, std::size_t n, std::uint64_t hash) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    hash ^= p[i];
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

const char* ModelArchive::checksumAttribute(int format_version) {
  switch (format_version) {
    case 1:
      return "fnv1a64";
    case 2:
      return "xxh3_64";
    default:
      throw std::invalid_argument("model file format version " + std::to_string(format_version) + " is unknown");
  }
}

std::uint64_t ModelArchive::entryChecksum(const std::string& name, const Entry& e, int format_version) {
  ArchiveHash h = entryChecksumPrefix(name, e.kind, e.shape, format_version);
  switch (e.kind) {
    case EntryKind::MatrixF32:
      h.update(e.f32.data(), e.f32.size() * sizeof(float));
      break;
    case EntryKind::MatrixF64:
      h.update(e.f64.data(), e.f64.size() * sizeof(double));
      break;
    case EntryKind::VectorI32:
      h.update(e.i32.data(), e.i32.size() * sizeof(std::int32_t));
      break;
    default:
      h.update(e.text.data(), e.text.size());
  }
  return h.digest();
}

std::uint64_t ModelArchive::rootChecksum() const {
  std::vector<std::pair<std::string, std::uint64_t>> sums;
  sums.reserve(entries_.size());
  for (const auto& [name, e] : entries_) sums.emplace_back(name, entryChecksum(name, e));
  return rootChecksumOf(sums, kFormatVersion);
}

void ModelArchive::fail(Kind kind, const std::string& problem) const {
  throw ModelFileError(kind, source_, problem);
}

void ModelArchive::put(const std::string& name, Entry e) {
  const auto parts = splitName(name);
  for (const auto& p : parts)
    if (!validComponent(p))
      throw std::invalid_argument("ModelArchive: invalid entry name '" + name +
                                  "' (use '/'-separated components of [A-Za-z0-9_.-])");
  // An entry cannot also be a group, or sit inside another entry.
  if (containsGroup(name))
    throw std::invalid_argument("ModelArchive: '" + name + "' is already a group of entries");
  std::string prefix;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    prefix += (i ? "/" : "") + parts[i];
    if (entries_.count(prefix))
      throw std::invalid_argument("ModelArchive: cannot store '" + name + "': '" + prefix +
                                  "' is an entry, not a group");
  }
  entries_[name] = std::move(e);
}

void ModelArchive::putMatrixRowMajor(const std::string& name, std::size_t rows, std::size_t cols,
                                     std::vector<float> data) {
  if (data.size() != rows * cols)
    throw std::invalid_argument("ModelArchive::putMatrixRowMajor: size mismatch for '" + name +
                                "'");
  Entry e;
  e.kind = EntryKind::MatrixF32;
  e.shape = {rows, cols};
  e.f32 = std::move(data);
  put(name, std::move(e));
}

void ModelArchive::putMatrixRowMajor(const std::string& name, std::size_t rows, std::size_t cols,
                                     std::vector<double> data) {
  if (data.size() != rows * cols)
    throw std::invalid_argument("ModelArchive::putMatrixRowMajor: size mismatch for '" + name +
                                "'");
  Entry e;
  e.kind = EntryKind::MatrixF64;
  e.shape = {rows, cols};
  e.f64 = std::move(data);
  put(name, std::move(e));
}

void ModelArchive::putInts(const std::string& name, const std::vector<int>& v) {
  Entry e;
  e.kind = EntryKind::VectorI32;
  e.shape = {static_cast<std::uint64_t>(v.size())};
  e.i32.assign(v.begin(), v.end());
  put(name, std::move(e));
}

void ModelArchive::putString(const std::string& name, const std::string& s) {
  if (s.find('\0') != std::string::npos)
    throw std::invalid_argument("ModelArchive: string entry '" + name + "' contains a NUL byte");
  Entry e;
  e.kind = EntryKind::String;
  e.text = s;
  put(name, std::move(e));
}

void ModelArchive::putStrings(const std::string& name, const std::vector<std::string>& v) {
  putJson(name, nlohmann::json(v));
}

void ModelArchive::putJson(const std::string& name, const nlohmann::json& j) {
  Entry e;
  e.kind = EntryKind::Json;
  e.text = j.dump();
  put(name, std::move(e));
}

void ModelArchive::putScalar(const std::string& name, double value) {
  putMatrixRowMajor(name, 1, 1, std::vector<double>{value});
}

ModelArchive::EntryKind ModelArchive::kind(const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) fail(Kind::MissingEntry, "missing entry '" + name + "'");
  return it->second.kind;
}

std::vector<std::string> ModelArchive::names(const std::string& prefix) const {
  std::vector<std::string> out;
  for (const auto& kv : entries_)
    if (kv.first.compare(0, prefix.size(), prefix) == 0) out.push_back(kv.first);
  return out;
}

bool ModelArchive::containsGroup(const std::string& group) const {
  const std::string p = group + "/";
  auto it = entries_.lower_bound(p);
  return it != entries_.end() && it->first.compare(0, p.size(), p) == 0;
}

const ModelArchive::Entry& ModelArchive::entry(const std::string& name, EntryKind kind) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) fail(Kind::MissingEntry, "missing entry '" + name + "'");
  checkKind(source_, name, it->second.kind, kind);
  return it->second;
}

const ModelArchive::Entry& ModelArchive::matrixEntry(const std::string& name, EntryKind kind,
                                                     long rows, long cols) const {
  const Entry& e = entry(name, kind);
  checkShape(source_, name, e.shape, rows, cols);
  return e;
}

std::vector<int> ModelArchive::getInts(const std::string& name, long size) const {
  const Entry& e = entry(name, EntryKind::VectorI32);
  checkShape(source_, name, e.shape, size, -1);
  return std::vector<int>(e.i32.begin(), e.i32.end());
}

const std::string& ModelArchive::getString(const std::string& name) const {
  return entry(name, EntryKind::String).text;
}

nlohmann::json ModelArchive::getJson(const std::string& name) const {
  const Entry& e = entry(name, EntryKind::Json);
  try {
    return nlohmann::json::parse(e.text);
  } catch (const nlohmann::json::exception& ex) {
    fail(Kind::BadContent, "entry '" + name + "' is not valid JSON: " + ex.what());
  }
}

std::vector<std::string> ModelArchive::getStrings(const std::string& name) const {
  const nlohmann::json j = getJson(name);
  if (!j.is_array()) fail(Kind::BadContent, "entry '" + name + "' is not a JSON array of strings");
  std::vector<std::string> out;
  for (const auto& s : j) {
    if (!s.is_string())
      fail(Kind::BadContent, "entry '" + name + "' is not a JSON array of strings");
    out.push_back(s.get<std::string>());
  }
  return out;
}

double ModelArchive::getScalar(const std::string& name) const {
  return matrixEntry(name, EntryKind::MatrixF64, 1, 1).f64[0];
}

// ------------------------------------------------------------------------------------
// Saving

void ModelArchive::save(const std::string& path) const {
  const fs::path target(path);
  if (target.filename().empty()) throw ModelFileError(Kind::Io, path, "not a file name");
  // The whole file is built in memory by HDF5's core driver (no backing store), then
  // written from that buffer with one atomic write (temporary, fsync, rename). libhdf5 1.10 does not
  // survive a failed write() on a real file: closing the handles after EFBIG/ENOSPC
  // segfaults in H5F__close (docs/reliability.md), so HDF5 never touches the disk here
  // and a full disk is an ordinary write error of writeFileAtomically.
  std::string write_error;
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    silenceHdf5();
    try {
      std::uint64_t payload = 0;
      for (const auto& kv : entries_)
        payload += kv.second.f32.size() * 4 + kv.second.f64.size() * 8 + kv.second.i32.size() * 4 +
                   kv.second.text.size() + 512;
      ArchivePropertyLists pl;
      // Grow the memory image in steps of about an eighth of the expected size.
      pl.fapl.setCore(static_cast<std::size_t>(std::max<std::uint64_t>(payload / 8, 1 << 16)), false);
      // The name only identifies the in-memory file inside HDF5; nothing is created.
      H5::H5File file(target.filename().string() + ".in-memory", H5F_ACC_TRUNC, pl.fcpl, pl.fapl);
      {
        H5::Group root = file.openGroup("/");
        writeRootAttributes(root, entries_.size(), rootChecksum());
        std::map<std::string, H5::Group> groups;
        for (const auto& [name, e] : entries_) {
          H5::Group parent = parentGroup(root, name, groups, pl.gcpl);
          writeEntry(parent, splitName(name).back(), name, e, pl.dcpl);
        }
      }
      // Every object is closed: flush the metadata cache into the memory image.
      if (H5Fflush(file.getId(), H5F_SCOPE_GLOBAL) < 0)
        throw H5::FileIException("ModelArchive::save", "H5Fflush failed");
      const ssize_t size = H5Fget_file_image(file.getId(), nullptr, 0);  // the image's size (EOA)
      if (size <= 0) throw H5::FileIException("ModelArchive::save", "H5Fget_file_image failed");
      const std::size_t n = static_cast<std::size_t>(size);
      // Write the core driver's own buffer (no copy of a feature store of many GB): its
      // handle is the address of the buffer pointer. Trusted only if it holds this
      // image's superblock (signature, version 2+, end-of-file address = size); else copy.
      const char* mem = nullptr;
      void* handle = nullptr;
      if (H5Fget_vfd_handle(file.getId(), H5P_DEFAULT, &handle) >= 0 && handle)
        mem = *static_cast<const char* const*>(handle);
      H5Eclear2(H5E_DEFAULT);
      std::vector<char> head;
      if (mem) {
        head.assign(mem, mem + std::min<std::size_t>(n, 256));
        const auto* u = reinterpret_cast<const unsigned char*>(head.data());
        std::uint64_t eof = 0;
        static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
        const bool ok = head.size() >= 48 && std::memcmp(u, sig, 8) == 0 && u[8] >= 2 && u[9] == 8 &&
                        (std::memcpy(&eof, u + 28, 8), eof == n);  // 8-byte addresses, little-endian
        if (!ok) mem = nullptr;
      }
      std::vector<char> image;
      if (!mem) {  // copy the whole image
        image.resize(n);
        if (H5Fget_file_image(file.getId(), image.data(), n) != size)
          throw H5::FileIException("ModelArchive::save", "H5Fget_file_image failed");
        head.assign(image.begin(), image.begin() + std::min<std::size_t>(n, 256));
        mem = image.data();
      }
      closedSuperblock(head);
      try {
        writeFileAtomically(path, {{head.data(), head.size()}, {mem + head.size(), n - head.size()}});
      } catch (const std::runtime_error& e) {
        // The message names the file ("<path>: write failed: No space left on device").
        std::string what = e.what();
        if (what.compare(0, path.size() + 2, path + ": ") == 0) what = what.substr(path.size() + 2);
        write_error = what;
      }
      file.close();
    } catch (const H5::Exception& e) {
      throw ModelFileError(Kind::Io, path, "cannot build the model file in memory: " + hdf5Detail(e));
    }
  }
  if (!write_error.empty()) throw ModelFileError(Kind::Io, path, write_error);
}

// ------------------------------------------------------------------------------------
// Loading

ModelArchive ModelArchive::load(const std::string& path) {
  ModelArchive archive;
  archive.source_ = path;
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  silenceHdf5();
  try {
    const OpenedArchive opened = openArchive(path);
    archive.version_ = opened.version;
    // Each entry is read and checked as it is met, so a bad entry is named before the
    // root checksum (over the verified entry checksums) is compared.
    std::vector<std::pair<std::string, std::uint64_t>> sums;
    visitDatasets(opened.file.openGroup("/"), "", path, opened.version,
                  [&](const H5::DataSet& ds, const std::string& name, const ArchiveReader::EntryInfo& info) {
                    archive.entries_[name] = readEntry(ds, name, info, path, opened.version);
                    sums.emplace_back(name, info.checksum);
                  });
    std::sort(sums.begin(), sums.end());
    checkRoot(path, sums, opened);
  } catch (const H5::Exception& e) {
    throwUnreadable(path, e);
  }
  return archive;
}

}  // namespace kdes::io
