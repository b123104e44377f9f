// ModelArchive: HDF5 model files with checksums (see model_archive.h and
// docs/model_file.md for the layout): the in-memory archive, the checksums of every format
// version, and loading. Saving is io::ModelArchiveWriter's (model_archive_writer.cpp).
#include "kdes/io/model_archive.h"

#include <H5Cpp.h>
#include <xxhash.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <sstream>

#include "kdes/io/model_archive_writer.h"
#include "model_archive_hdf5.h"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "model files hash little-endian payload bytes; port the hashing first");

namespace kdes::io {
namespace {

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
}  // namespace

// ------------------------------------------------------------------------------------
// Shared with ModelArchiveWriter and ArchiveReader (model_archive_hdf5.h)

namespace detail {

// The serial HDF5 library is not thread-safe: every file operation holds this lock.
std::mutex& hdf5Mutex() {
  static std::mutex m;
  return m;
}

// HDF5 keeps its automatic error printing per thread (a thread-safe build, as Debian's):
// each thread that touches a file turns it off once (a part written in the background by
// store extraction printed HDF5-DIAG stacks otherwise).
void silenceHdf5() {
  thread_local bool silenced = false;
  if (silenced) return;
  H5::Exception::dontPrint();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  silenced = true;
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

}  // namespace detail

using namespace detail;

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
  ModelArchiveWriter writer(path);
  writer.putReferenced(*this);
  writer.open();
  writer.commit();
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
