#include "kdes/pipeline/store_extraction.h"

#include <fcntl.h>
#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>

#include "kdes/io/atomic_file.h"
#include "kdes/io/model_archive.h"
#include "kdes/io/model_archive_writer.h"
#include "kdes/pipeline/extractor.h"

namespace kdes::pipeline {
namespace fs = std::filesystem;
namespace {

// Whether two files hold the same bytes (false when either is missing or unreadable).
bool sameFileContents(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec)) return true;  // one file (the hard link placed by an earlier run)
  const auto size = fs::file_size(a, ec);
  if (ec || fs::file_size(b, ec) != size || ec) return false;
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  std::vector<char> ba(1 << 20), bb(1 << 20);
  while (fa && fb) {
    fa.read(ba.data(), static_cast<std::streamsize>(ba.size()));
    fb.read(bb.data(), static_cast<std::streamsize>(bb.size()));
    if (fa.gcount() != fb.gcount() || !std::equal(ba.begin(), ba.begin() + fa.gcount(), bb.begin())) return false;
  }
  return fa.eof() && fb.eof();
}

// `to` becomes a hard link to `from` (or a copy of it when linking fails), replaced
// atomically: a temporary name in `to`'s folder, then rename.
void placeFileAtomically(const fs::path& from, const fs::path& to) {
  const fs::path tmp = to.parent_path() / ("." + to.filename().string() + ".link." + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_hard_link(from, tmp, ec);
  if (ec) {
    std::ifstream in(from, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in && !in.eof()) throw std::runtime_error(from.string() + ": cannot read");
    io::writeFileAtomically(to.string(), bytes);
    return;
  }
  fs::rename(tmp, to, ec);
  if (ec) {
    fs::remove(tmp);
    throw std::runtime_error(to.string() + ": cannot place the codebooks: " + ec.message());
  }
  io::syncParentFolder(to.string());
}


std::string formatSeconds(double s) {
  char buf[32];
  if (s < 0 || !std::isfinite(s)) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600, (static_cast<int>(s) % 3600) / 60);
  return buf;
}

/// The shard (0-based, of `count`) a part file or a part's temporary belongs to: its name
/// starts with the dataset position of its first frame ("part-0000042-0032.h5",
/// ".part-0000042-0032.h5.tmp.XXXXXX"), and shard i takes the positions equal to i modulo
/// count. -1 when the name has no position.
int partShard(const std::string& name, int count) {
  const std::size_t at = name.find("part-");
  if (at == std::string::npos) return -1;
  std::size_t k = at + 5;
  long pos = 0;
  int digits = 0;
  for (; k < name.size() && name[k] >= '0' && name[k] <= '9' && digits < 12; ++k, ++digits) pos = pos * 10 + (name[k] - '0');
  if (digits == 0 || k >= name.size() || name[k] != '-') return -1;
  return static_cast<int>(pos % count);
}

/// The merge lock: an exclusive open-file-description lock (fcntl F_OFD_SETLKW, waits) on
/// <out>/parts/.merge.lock, held while a run lists the parts and writes features.h5, so two
/// shards finishing at the same moment merge one after the other. Released when the
/// object goes away (or the process dies). Where the file system has no locks (ENOLCK,
/// e.g. NFS without lockd), the merge goes on unlocked, which is still correct: every
/// merge writes the same store to a temporary and renames it into place.
class MergeLock {
 public:
  MergeLock(const fs::path& path, const std::function<void(const std::string&)>& log) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      log("warning: " + path.string() + ": cannot open the merge lock (" + std::strerror(errno) +
          "); merging without it");
      return;
    }
    // Not empty, saying what it is to whoever finds it (every run writes the same bytes).
    static const char kNote[] = "kdes_extract: held (fcntl lock) while the parts are merged into features.h5\n";
    struct stat st {};
    if (::fstat(fd_, &st) == 0 && st.st_size == 0 && ::pwrite(fd_, kNote, sizeof kNote - 1, 0) < 0) {
      // Only a note: the lock works on an empty file too.
    }
    struct flock l {};
    l.l_type = F_WRLCK;
    l.l_whence = SEEK_SET;
#ifdef F_OFD_SETLKW
    const int cmd = F_OFD_SETLKW;
#else
    const int cmd = F_SETLKW;
#endif
    int rc;
    while ((rc = ::fcntl(fd_, cmd, &l)) != 0 && errno == EINTR) {
    }
    if (rc != 0) {
      log("warning: " + path.string() + ": cannot lock (" + std::strerror(errno) + "); merging without the lock");
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~MergeLock() {
    if (fd_ >= 0) ::close(fd_);  // closing the last descriptor of the description releases the lock
  }
  MergeLock(const MergeLock&) = delete;
  MergeLock& operator=(const MergeLock&) = delete;

 private:
  int fd_ = -1;
};

/// What identifies one version of a file: device, inode, size, modification time (ns).
/// All zero when the file does not exist.
struct FileVersion {
  dev_t dev = 0;
  ino_t ino = 0;
  off_t size = 0;
  long long mtime_ns = 0;
  bool exists = false;
  bool operator==(const FileVersion& o) const {
    return exists == o.exists && dev == o.dev && ino == o.ino && size == o.size && mtime_ns == o.mtime_ns;
  }
};

FileVersion fileVersion(const fs::path& p) {
  FileVersion v;
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return v;
  v.exists = true;
  v.dev = st.st_dev;
  v.ino = st.st_ino;
  v.size = st.st_size;
  v.mtime_ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return v;
}

}  // namespace

void parseShard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    for (char c : text)
      if (c != '/' && (c < '0' || c > '9')) throw std::invalid_argument("");
    std::size_t a = 0, b = 0;
    const int i = std::stoi(text.substr(0, slash), &a);
    const int n = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1 || n < 1 || i < 1 || i > n) throw std::invalid_argument("");
    index = i - 1;
    count = n;
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard expects I/N with 1 <= I <= N (e.g. 3/8), got \"" + text + "\"");
  }
}

std::vector<std::string> removeStaleExports(const std::string& output_dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  if (!fs::is_directory(output_dir, ec)) return removed;
  auto endsWith = [](const std::string& s, const std::string& t) {
    return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
  };
  for (const auto& e : fs::directory_iterator(output_dir, ec)) {
    const std::string name = e.path().filename().string();
    bool is_export = false;
    for (const char* suffix : {".category.libsvm", ".instance.libsvm", ".category.libsvm.classes", ".instance.libsvm.classes"})
      is_export = is_export || endsWith(name, suffix);
    if (!is_export || !e.is_regular_file(ec)) continue;
    if (fs::remove(e.path(), ec)) removed.push_back(e.path().string());
  }
  std::sort(removed.begin(), removed.end());
  return removed;
}

ExtractionSummary runExtraction(const frames::Dataset& dataset, const FrameFeatureFn& features,
                                const ExtractionOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  auto log = opt.log ? opt.log : [](const std::string& s) { std::cerr << s << "\n"; };
  if (opt.shard_count < 1 || opt.shard_index < 0 || opt.shard_index >= opt.shard_count)
    throw std::invalid_argument("bad shard " + std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count));
  const fs::path out(opt.output_dir), parts = out / "parts";
  std::error_code ec;
  fs::create_directories(parts, ec);
  if (ec || !fs::is_directory(parts))
    throw std::runtime_error(opt.output_dir + ": cannot create the output folder: " + ec.message());
  {  // Is the folder writable? (A clear error now beats one after an hour of work.)
    const fs::path probe = parts / ".write-test";
    try {
      io::writeFileAtomically(probe.string(), "ok");
      fs::remove(probe, ec);
    } catch (const std::exception& e) {
      throw std::runtime_error(opt.output_dir + ": output folder is not writable (" + e.what() + ")");
    }
  }

  // Remove temporaries of killed runs (a merge killed while writing leaves a hidden
  // .features.h5.tmp.XXXXXX as big as the store; a live shard's merge holds a lock on its
  // own, which is kept); collect finished frames from complete parts.
  io::ModelArchiveWriter::removeStaleTemporaries((out / "features.h5").string());
  // The store as this run found it: if another shard writes it while this one works, this
  // run does not merge again (see the merge below).
  const FileVersion store_at_start = fileVersion(out / "features.h5");
  std::set<std::string> done;
  std::vector<fs::path> part_files;
  for (const auto& e : fs::directory_iterator(parts)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(".part-", 0) == 0) {
      // A part's temporary: a killed write of THIS shard (a requeued task's earlier run),
      // removed; another shard's may be in flight right now (shards start at different
      // times and share the folder), so it is left to that shard.
      if (partShard(name, opt.shard_count) == opt.shard_index) fs::remove(e.path(), ec);
      continue;
    }
    if (name.rfind("part-", 0) != 0 || e.path().extension() != ".h5") continue;
    FeatureStore p;
    try {
      p = FeatureStore::load(e.path().string());
    } catch (const std::exception& ex) {
      // Atomic writes make this unlikely; a damaged part is set aside and recomputed.
      log("warning: " + std::string(ex.what()) + " -- moved aside, its frames will be recomputed");
      fs::rename(e.path(), e.path().string() + ".damaged", ec);
      continue;
    }
    if (p.config != opt.config)
      throw std::runtime_error(opt.output_dir + ": holds features made with another configuration (" +
                               e.path().filename().string() +
                               "); use a new output folder or the same descriptors and parameters");
    for (const auto& id : p.frames) done.insert(id.name());
    for (const auto& f : p.failed_frames) done.insert(f);
    part_files.push_back(e.path());
  }

  // The selection is part of the folder's configuration: a features.h5 of other frames
  // (an earlier command with other filters) would be taken for this run's store.
  std::set<std::string> selected;
  for (const auto& entry : dataset.entries()) selected.insert(entry.id.name());
  const fs::path store_file = out / "features.h5";
  if (fs::exists(store_file, ec)) {
    std::set<std::string> stored;
    bool same = false;
    try {
      const FeatureStoreReader old(store_file.string());
      for (const auto& id : old.metadata().frames) stored.insert(id.name());
      for (const auto& f : old.metadata().failed_frames) stored.insert(f);
      same = stored == selected;
    } catch (const std::exception&) {
      same = false;  // unreadable: rewritten by the merge
    }
    if (!same) {
      fs::remove(store_file, ec);
      log("removed " + store_file.string() + ": it held another selection of frames (" + std::to_string(stored.size()) +
          " frames; this run selects " + std::to_string(selected.size()) + "); it is rewritten when every selected frame is done");
    }
  }

  ExtractionSummary sum;
  sum.total = static_cast<int>(dataset.size());
  std::vector<int> todo;
  for (int i = 0; i < sum.total; ++i) {
    if (i % opt.shard_count != opt.shard_index) continue;
    ++sum.in_shard;
    if (done.count(dataset.entries()[i].id.name())) ++sum.already_done;
    else if (opt.describe) todo.push_back(i);
  }
  if (sum.already_done > 0)
    log("resuming: " + std::to_string(sum.already_done) + " of " + std::to_string(sum.in_shard) +
        " frames of this run are already done");

  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  const int batch = std::max(1, opt.batch_size);
  // Each part is written (fsync included) in the background while the next batch is
  // described: the frames do not wait for the disk. One write at a time; it is waited for
  // before the next one starts and before the merge, and its errors surface there.
  std::future<void> writing;
  int frames_written = 0;
  const auto finishWrite = [&] {
    if (!writing.valid()) return;
    writing.get();
    if (opt.after_part) opt.after_part(frames_written);
  };
  for (std::size_t start = 0; start < todo.size() && !sum.stopped_on_error; start += batch) {
    const std::size_t n = std::min<std::size_t>(batch, todo.size() - start);
    std::vector<std::map<std::string, Eigen::VectorXf>> results(n);
    std::vector<std::string> errors(n);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (long k = 0; k < static_cast<long>(n); ++k) {
      const auto& entry = dataset.entries()[todo[start + k]];
      try {
        const frames::RGBDFrame frame = frames::loadFrame(entry.paths);
        results[k] = features(frame);
        if (results[k].empty()) errors[k] = entry.paths.depth + ": no features computed";
      } catch (const std::exception& e) {
        errors[k] = e.what();
        if (errors[k].find(entry.id.name()) == std::string::npos) errors[k] = entry.paths.depth + ": " + errors[k];
      }
    }
    FeatureStore part;
    part.config = opt.config;
    std::size_t kept = n;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& entry = dataset.entries()[todo[start + k]];
      if (!errors[k].empty()) {
        log("skipped frame " + entry.id.name() + ": " + errors[k]);
        ++sum.failed;
        if (opt.fail_on_error) {
          sum.stopped_on_error = true;
          kept = k;  // keep the frames before the first failure, as a sequential run would
          break;
        }
        part.addFailure(entry.id.name(), errors[k]);
        continue;
      }
      part.add(entry.id, results[k]);
      ++sum.computed;
    }
    finishWrite();
    frames_written = sum.already_done + sum.computed + sum.failed;
    if (part.size() + part.failed_frames.size() > 0) {
      char name[64];
      std::snprintf(name, sizeof name, "part-%07d-%04zu.h5", todo[start], kept);
      writing = std::async(std::launch::async, [p = std::move(part), path = (parts / name).string()] { p.save(path); });
    } else if (opt.after_part) {
      opt.after_part(frames_written);
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int done_now = sum.computed + sum.failed;
    const double fps = done_now / std::max(secs, 1e-9);
    const int left = static_cast<int>(todo.size()) - done_now;
    char line[160];
    std::snprintf(line, sizeof line, "%s%d/%d frames  %.1f frames/s  %s left%s", opt.progress_tty ? "\r" : "",
                  sum.already_done + done_now, sum.in_shard, fps, formatSeconds(left / std::max(fps, 1e-9)).c_str(),
                  sum.failed ? ("  (" + std::to_string(sum.failed) + " skipped)").c_str() : "");
    log(line);
  }
  finishWrite();
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!opt.merge) return sum;

  // Merge when every frame of the dataset is in some part, streaming: features.h5 is
  // written by io::ModelArchiveWriter row block by row block, so the merge holds one part
  // in memory at a time, never the store (whose size grows with the number of frames).
  // Pass 1 reads every part's frame list and failures; the final row of each frame is
  // what FeatureStore::sortFrames gives the concatenation of the parts in name order
  // (natural frame order, the first of duplicate frames kept), so the store is the one
  // the in-memory merge (append + sortFrames + save) wrote, value for value. Pass 2
  // loads each part again and writes its columns into their final rows.
  //
  // Under the merge lock: two shards that finish at the same moment take turns, and the
  // second (which then also sees every part) finds the store the first wrote since it
  // started, holding exactly the frames and failures of the parts, and does not write it
  // again. A run that found the store already there at its start (a rerun of a finished
  // folder) merges again, as before.
  const MergeLock merge_lock(parts / ".merge.lock", log);
  std::vector<fs::path> part_paths;
  for (const auto& e : fs::directory_iterator(parts)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("part-", 0) == 0 && e.path().extension() == ".h5") part_paths.push_back(e.path());
  }
  std::sort(part_paths.begin(), part_paths.end());  // directory order is not deterministic
  std::set<std::string> present;
  std::map<std::string, Eigen::Index> dims;  // descriptor -> rows
  FeatureStore index;                        // every part's frames and failures, no features
  index.config = opt.config;
  std::vector<std::size_t> first(part_paths.size(), 0), count(part_paths.size(), 0);
  std::vector<bool> use(part_paths.size(), false);
  for (std::size_t i = 0; i < part_paths.size(); ++i) {
    const FeatureStore p = FeatureStore::load(part_paths[i].string());
    if (p.config != opt.config) continue;
    use[i] = true;
    for (const auto& id : p.frames) present.insert(id.name());
    for (const auto& f : p.failed_frames) present.insert(f);
    if (dims.empty())
      for (const auto& [name, m] : p.features) dims[name] = m.rows();
    first[i] = index.frames.size();
    count[i] = p.frames.size();
    index.frames.insert(index.frames.end(), p.frames.begin(), p.frames.end());
    for (std::size_t k = 0; k < p.failed_frames.size(); ++k)
      if (selected.count(p.failed_frames[k])) index.addFailure(p.failed_frames[k], p.failure_reasons[k]);
    if (p.frames.empty()) continue;
    bool same = p.features.size() == dims.size();
    for (const auto& [name, m] : p.features) same = same && dims.count(name) && dims.at(name) == m.rows();
    if (!same)
      throw std::runtime_error(part_paths[i].string() + ": its descriptors differ from the other parts' (cannot merge)");
  }
  for (const auto& entry : dataset.entries()) sum.missing += !present.count(entry.id.name());
  if (sum.missing > 0) return sum;  // other shards (or a stopped run) pending
  // Rows of frames outside the selection are dropped like duplicates (-1): their parts
  // stay as a cache, the store holds the selection only.
  std::vector<int> order;
  for (int k : index.sortedOrder())
    if (selected.count(index.frames[static_cast<std::size_t>(k)].name())) order.push_back(k);
  std::vector<long> final_row(index.frames.size(), -1);  // -1: a duplicate or not selected, dropped
  for (std::size_t k = 0; k < order.size(); ++k) final_row[static_cast<std::size_t>(order[k])] = static_cast<long>(k);
  const std::vector<frames::FrameId> unsorted = index.frames;  // the parts' frames, in part order
  {
    std::vector<frames::FrameId> kept;
    for (const frames::FrameId& id : index.frames)
      if (selected.count(id.name())) kept.push_back(id);
    index.frames = std::move(kept);
  }
  index.sortFrames();  // the merged store's frames and failures

  sum.store_path = (out / "features.h5").string();
  sum.failed_total = static_cast<int>(index.failed_frames.size());
  if (const FileVersion now = fileVersion(out / "features.h5"); now.exists && !(now == store_at_start)) {
    bool same = false;
    try {
      const FeatureStoreReader reader(sum.store_path);
      const FeatureStore& m = reader.metadata();
      same = m.config == opt.config && m.frames == index.frames && m.failed_frames == index.failed_frames;
    } catch (const std::exception&) {
      same = false;  // unreadable: written again below
    }
    if (same) {
      log("merge: " + sum.store_path + " was written by another shard while this one ran; it holds every frame");
      sum.merged = true;
      return sum;
    }
  }
  io::ModelArchiveWriter writer(sum.store_path);
  {
    io::ModelArchive metadata;
    index.putMetadata(metadata);
    writer.put(metadata);
  }
  for (const auto& [name, rows] : dims)
    writer.declareMatrix("features/" + name, io::ModelArchive::EntryKind::MatrixF32, order.size(),
                         static_cast<std::size_t>(rows));
  writer.open();
  for (std::size_t i = 0; i < part_paths.size(); ++i) {
    if (!use[i] || count[i] == 0) continue;
    const FeatureStore p = FeatureStore::load(part_paths[i].string());
    const std::size_t n = p.frames.size();
    bool same = n == count[i] && p.features.size() == dims.size();
    for (std::size_t r = 0; same && r < n; ++r) same = p.frames[r] == unsorted[first[i] + r];
    if (!same) throw std::runtime_error(part_paths[i].string() + ": changed while the parts were merged");
    // features/<name> is n x dim row-major = the part's dim x n column-major matrix: the
    // part's columns r..r+len-1 that go to consecutive final rows are one block.
    for (const auto& [name, m] : p.features) {
      const auto dim = static_cast<std::size_t>(m.rows());
      for (std::size_t r = 0; r < n;) {
        const long row = final_row[first[i] + r];
        std::size_t len = 1;
        if (row < 0) {
          ++r;
          continue;
        }
        while (r + len < n && final_row[first[i] + r + len] == row + static_cast<long>(len)) ++len;
        writer.writeRows("features/" + name, static_cast<std::size_t>(row), len, m.data() + r * dim);
        r += len;
      }
    }
  }
  writer.commit();
  sum.merged = true;
  sum.wrote_store = true;
  return sum;
}

nlohmann::json storedConfig(const std::vector<DescriptorType>& types, const PipelineConfig& config) {
  return {{"descriptors", joinDescriptorNames(types)}, {"config", toJson(config)}};
}

StoreExtractionResult extractStore(const frames::Dataset& dataset, PipelineConfig config,
                                   const std::vector<DescriptorType>& types, const StoreExtractionOptions& options) {
  static const std::set<std::string> stages{"all", "codebooks", "features", "parts", "merge"};
  if (!stages.count(options.stage)) throw std::invalid_argument("unknown stage \"" + options.stage + "\"");
  // Depth-only data asked for the (colour) default covariance set: the depth-only set, said;
  // then whatever still needs colour that the data lacks is refused up front.
  if (const std::string note = adaptCovarianceToDataset(config, types, dataset); !note.empty() && options.notice)
    options.notice(note);
  if (const std::string why = missingColorReason(types, config, dataset); !why.empty())
    throw std::runtime_error(dataset.root() + ": " + why);
  const std::string& out = options.features.output_dir;
  const fs::path out_dir(out);
  StoreExtractionResult result;
  result.codebooks_path = (out_dir / "codebooks.h5").string();
  const std::string& codebook_path = result.codebooks_path;
  const nlohmann::json stored_config = storedConfig(types, config);
  auto say = [&](const std::string& m) {
    if (options.features.log) options.features.log(m);
  };

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir))
    throw std::runtime_error(out + ": cannot create the output folder" + (ec ? ": " + ec.message() : ""));
  Codebooks books;
  // Codebooks made for other descriptors (a superset) serve if every descriptor asked for
  // here has its codebook made with the same parameters (codebookMismatch).
  auto codebooksMatch = [&](const io::ModelArchive& a) {
    if (!a.contains("config"))
      throw std::runtime_error(a.source() + ": not a codebook file of kdes_extract (no config entry)");
    if (const std::string why = codebookMismatch(a.getJson("config"), types, config); !why.empty())
      throw std::runtime_error(a.source() + ": the codebooks do not fit this run: " + why);
  };
  if (!options.codebooks_from.empty()) {
    const fs::path from = fs::is_directory(options.codebooks_from) ? fs::path(options.codebooks_from) / "codebooks.h5"
                                                                   : fs::path(options.codebooks_from);
    io::ModelArchive a = io::ModelArchive::load(from.string());
    codebooksMatch(a);
    books = loadCodebooks(a, types, config);
    // The output folder keeps the codebooks (a rerun finds them), placed only when they
    // differ: a hard link to the given file (kdes never modifies a file in place, so the
    // two stay equal), or a copy on another file system; atomically either way.
    if (fs::absolute(from) != fs::absolute(codebook_path) && !sameFileContents(from, codebook_path))
      placeFileAtomically(from, codebook_path);
    say("codebooks: taken from " + from.string());
  } else if (fs::exists(codebook_path)) {
    io::ModelArchive a = io::ModelArchive::load(codebook_path);
    codebooksMatch(a);
    books = loadCodebooks(a, types, config);
    say("codebooks: reusing " + codebook_path);
  } else if (options.stage == "features" || options.stage == "parts" || options.stage == "merge") {
    throw std::runtime_error(codebook_path +
                             ": no codebooks yet (run with --stage codebooks or all first, or pass --codebooks)");
  } else {
    CodebookOptions co;
    co.threads = options.features.threads;
    co.log = options.features.log;
    const LocalExtractor local(config, types);
    books = learnCodebooks(dataset, local, co);
    io::ModelArchive a;
    a.putString("store/kind", "kdes-codebooks");
    a.putJson("config", stored_config);
    saveCodebooks(a, books);
    a.save(codebook_path);
    say("codebooks: saved " + codebook_path);
  }
  if (options.stage == "codebooks") return result;

  // The extractor (kernel PCA bases, spin kernel maps, EMK models in double) is made on
  // the first frame to describe: a run that finds every frame done only merges.
  std::optional<FeatureExtractor> extractor;
  std::once_flag made;
  const auto describe = [&](const frames::RGBDFrame& f) {
    std::call_once(made, [&] { extractor.emplace(config, types, std::move(books)); });
    return (*extractor)(f);
  };
  ExtractionOptions eo = options.features;
  eo.describe = options.stage != "merge";
  eo.merge = options.stage != "parts";
  eo.config = stored_config;
  result.features_run = true;
  result.summary = runExtraction(dataset, describe, eo);
  return result;
}

std::vector<std::string> exportLibsvmFiles(const std::string& store_path, const std::string& output_dir) {
  std::vector<std::string> out;
  const auto store = FeatureStore::load(store_path);
  for (const auto& [name, m] : store.features)
    for (bool inst : {false, true}) {
      const std::string p = (fs::path(output_dir) / (name + (inst ? ".instance" : ".category") + ".libsvm")).string();
      store.exportLibsvm(p, {name}, inst);
      out.push_back(p);
    }
  return out;
}

}  // namespace kdes::pipeline
