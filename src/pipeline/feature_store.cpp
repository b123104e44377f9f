#include "kdes/pipeline/feature_store.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include "kdes/io/atomic_file.h"
#include "kdes/frames/dataset.h"
#include "kdes/io/model_archive.h"

namespace kdes::pipeline {

void FeatureStore::add(const frames::FrameId& id, const std::map<std::string, Eigen::VectorXf>& feats) {
  if (frames.empty() && features.empty()) {
    for (const auto& [name, v] : feats) features[name] = Eigen::MatrixXf(v.size(), 0);
  }
  if (feats.size() != features.size())
    throw std::invalid_argument("feature store: frame " + id.name() + " has " + std::to_string(feats.size()) +
                                " descriptors, the store " + std::to_string(features.size()));
  for (const auto& [name, v] : feats) {
    auto it = features.find(name);
    if (it == features.end()) throw std::invalid_argument("feature store: unknown descriptor " + name);
    if (it->second.rows() != v.size())
      throw std::invalid_argument("feature store: " + name + " of frame " + id.name() + " has " +
                                  std::to_string(v.size()) + " values, expected " + std::to_string(it->second.rows()));
  }
  for (const auto& [name, v] : feats) {
    Eigen::MatrixXf& m = features[name];
    m.conservativeResize(Eigen::NoChange, m.cols() + 1);
    m.col(m.cols() - 1) = v;
  }
  frames.push_back(id);
}

void FeatureStore::addFailure(const std::string& frame_name, const std::string& reason) {
  failed_frames.push_back(frame_name);
  failure_reasons.push_back(reason);
}

std::vector<int> FeatureStore::sortedOrder() const {
  std::vector<int> order(frames.size());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    const auto &x = frames[a], &y = frames[b];
    if (x.category != y.category) return frames::naturalLess(x.category, y.category);
    return x < y;
  };
  std::stable_sort(order.begin(), order.end(), less);
  std::vector<int> keep;
  for (int i : order)
    if (keep.empty() || frames[keep.back()] != frames[i]) keep.push_back(i);
  return keep;
}

void FeatureStore::sortFrames() {
  const std::vector<int> keep = sortedOrder();
  std::vector<frames::FrameId> f;
  for (int i : keep) f.push_back(frames[i]);
  for (auto& [name, m] : features) {
    Eigen::MatrixXf s(m.rows(), static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) s.col(static_cast<Eigen::Index>(k)) = m.col(keep[k]);
    m = std::move(s);
  }
  frames = std::move(f);
  // Failures: unique by frame name, natural order; a frame described later is not a failure.
  std::set<std::string> described;
  for (const auto& id : frames) described.insert(id.name());
  std::vector<std::pair<std::string, std::string>> fails;
  for (std::size_t i = 0; i < failed_frames.size(); ++i)
    if (!described.count(failed_frames[i])) fails.push_back({failed_frames[i], failure_reasons[i]});
  std::stable_sort(fails.begin(), fails.end(), [](const auto& a, const auto& b) { return frames::naturalLess(a.first, b.first); });
  fails.erase(std::unique(fails.begin(), fails.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
              fails.end());
  failed_frames.clear();
  failure_reasons.clear();
  for (auto& [f1, r] : fails) {
    failed_frames.push_back(f1);
    failure_reasons.push_back(r);
  }
}

void FeatureStore::append(const FeatureStore& other) {
  if (frames.empty() && features.empty()) {
    for (const auto& [name, m] : other.features) features[name] = Eigen::MatrixXf(m.rows(), 0);
    if (config.empty()) config = other.config;
  }
  if (!other.frames.empty()) {
    if (other.features.size() != features.size())
      throw std::invalid_argument("feature store: cannot merge stores with different descriptor sets");
    for (const auto& [name, m] : other.features) {
      auto it = features.find(name);
      if (it == features.end() || it->second.rows() != m.rows())
        throw std::invalid_argument("feature store: cannot merge: descriptor " + name + " differs");
    }
    for (auto& [name, m] : features) {
      const Eigen::MatrixXf& o = other.features.at(name);
      Eigen::MatrixXf c(m.rows(), m.cols() + o.cols());
      c << m, o;
      m = std::move(c);
    }
    frames.insert(frames.end(), other.frames.begin(), other.frames.end());
  }
  failed_frames.insert(failed_frames.end(), other.failed_frames.begin(), other.failed_frames.end());
  failure_reasons.insert(failure_reasons.end(), other.failure_reasons.begin(), other.failure_reasons.end());
}

void FeatureStore::putMetadata(io::ModelArchive& a) const {
  const FeatureStore& s = *this;
  a.putString("store/kind", "kdes-features");
  std::vector<std::string> cats, names;
  std::vector<int> inst, video, frame;
  for (const auto& f : s.frames) {
    names.push_back(f.name());
    cats.push_back(f.category);
    inst.push_back(f.instance);
    video.push_back(f.video);
    frame.push_back(f.frame);
  }
  a.putStrings("frames/category", cats);
  a.putInts("frames/instance", inst);
  a.putInts("frames/video", video);
  a.putInts("frames/frame", frame);
  a.putStrings("frames/name", names);  // for readers that want the names (h5py): redundant with the ids
  a.putStrings("failures/frames", s.failed_frames);
  a.putStrings("failures/reasons", s.failure_reasons);
  a.putJson("config", s.config);
}

namespace {
// features/<name> is n x dim row-major: exactly the memory of the dim x n column-major
// matrix (column i = frame i), so the values are copied without a transposed temporary.
void putFeatures(io::ModelArchive& a, const std::string& name, const Eigen::MatrixXf& m) {
  a.putMatrixRowMajor("features/" + name, static_cast<std::size_t>(m.cols()), static_cast<std::size_t>(m.rows()),
                      std::vector<float>(m.data(), m.data() + m.size()));
}
}  // namespace

void FeatureStore::save(const std::string& path) const {
  io::ModelArchive a;
  putMetadata(a);
  for (const auto& [name, m] : features) putFeatures(a, name, m);
  a.save(path);
}

void FeatureStore::saveAndRelease(const std::string& path) {
  io::ModelArchive a;
  putMetadata(a);
  for (auto& [name, m] : features) {
    putFeatures(a, name, m);
    m = Eigen::MatrixXf();
  }
  features.clear();
  a.save(path);
}

FeatureStore FeatureStore::load(const std::string& path, const std::vector<std::string>& descriptors) {
  return FeatureStoreReader(path).load(descriptors);
}

namespace {
const std::string kFeaturesPrefix = "features/";
}  // namespace

FeatureStoreReader::FeatureStoreReader(const std::string& path) : archive_(path) {
  // Every entry but the feature matrices (small: ids, failures, config) is read whole.
  std::vector<std::string> small;
  for (const auto& name : archive_.names())
    if (name.compare(0, kFeaturesPrefix.size(), kFeaturesPrefix) != 0) small.push_back(name);
  const io::ModelArchive a = archive_.read(small);
  if (!a.contains("store/kind") || a.getString("store/kind") != "kdes-features")
    throw io::ModelFileError(io::ModelFileError::Kind::WrongFormat, path,
                             "a kdes archive but not a feature store (store/kind is not kdes-features)");
  FeatureStore& s = metadata_;
  const auto cats = a.getStrings("frames/category");
  const long n = static_cast<long>(cats.size());
  const auto inst = a.getInts("frames/instance", n), video = a.getInts("frames/video", n),
             frame = a.getInts("frames/frame", n);
  for (long i = 0; i < n; ++i) s.frames.push_back({cats[i], inst[i], video[i], frame[i]});
  if (a.contains("frames/name")) {  // stores before kdes 0.1's frames/name lack it: the ids suffice
    const auto names = a.getStrings("frames/name");
    bool same = static_cast<long>(names.size()) == n;
    for (long i = 0; same && i < n; ++i) same = names[static_cast<std::size_t>(i)] == s.frames[static_cast<std::size_t>(i)].name();
    if (!same)
      throw io::ModelFileError(io::ModelFileError::Kind::BadContent, path, "frames/name does not match frames/category, instance, video, frame");
  }
  for (const auto& name : archive_.names(kFeaturesPrefix)) {
    archive_.matrixInfo(name, io::ModelArchive::EntryKind::MatrixF32, n, -1);  // n x dim
    descriptors_.push_back(name.substr(kFeaturesPrefix.size()));
  }
  s.failed_frames = a.getStrings("failures/frames");
  s.failure_reasons = a.getStrings("failures/reasons");
  if (s.failed_frames.size() != s.failure_reasons.size())
    throw io::ModelFileError(io::ModelFileError::Kind::BadContent, path, "failures/frames and failures/reasons differ in length");
  s.config = a.getJson("config");
}

FeatureStore FeatureStoreReader::load(const std::vector<std::string>& descriptors) const {
  for (const auto& d : descriptors)
    if (std::find(descriptors_.begin(), descriptors_.end(), d) == descriptors_.end()) {
      std::string have;
      for (const auto& h : descriptors_) have += (have.empty() ? "" : ", ") + h;
      throw std::invalid_argument(path() + ": the feature store has no descriptor \"" + d + "\" (it has: " + have + ")");
    }
  FeatureStore s = metadata_;
  const auto n = static_cast<long>(s.frames.size());
  for (const auto& d : descriptors_) {
    if (!descriptors.empty() && std::find(descriptors.begin(), descriptors.end(), d) == descriptors.end()) continue;
    const std::string name = kFeaturesPrefix + d;
    const std::uint64_t cols = archive_.matrixInfo(name, io::ModelArchive::EntryKind::MatrixF32, n, -1).shape[1];
    if (cols > static_cast<std::uint64_t>(std::numeric_limits<Eigen::Index>::max()) / sizeof(float) /
                   std::max<std::uint64_t>(static_cast<std::uint64_t>(n), 1))
      throw io::ModelFileError(io::ModelFileError::Kind::BadContent, path(),
                               "entry '" + name + "' has " + std::to_string(cols) + " columns, more than memory can hold");
    const auto dim = static_cast<Eigen::Index>(cols);
    // features/<d> is n x dim row-major in the file: the memory of the dim x n
    // column-major matrix (column i = frame i), so HDF5 reads straight into it.
    Eigen::MatrixXf m(dim, n);
    archive_.readMatrix(name, m.data(), n, dim);
    s.features.emplace(d, std::move(m));
  }
  return s;
}

Eigen::Index FeatureStoreReader::dim(const std::string& d) const {
  if (std::find(descriptors_.begin(), descriptors_.end(), d) == descriptors_.end())
    throw std::invalid_argument(path() + ": the feature store has no descriptor \"" + d + "\"");
  const auto n = static_cast<long>(metadata_.frames.size());
  return static_cast<Eigen::Index>(
      archive_.matrixInfo(kFeaturesPrefix + d, io::ModelArchive::EntryKind::MatrixF32, n, -1).shape[1]);
}

void FeatureStoreReader::readRows(const std::string& d, long first, long count, Eigen::MatrixXf& out) const {
  const Eigen::Index k = dim(d);
  const auto n = static_cast<long>(metadata_.frames.size());
  if (first < 0 || count < 0 || first + count > n)
    throw std::invalid_argument(path() + ": frames " + std::to_string(first) + " + " + std::to_string(count) +
                                " are outside the store's " + std::to_string(n));
  out.resize(k, count);  // n x dim row-major in the file: the memory of dim x n column-major
  archive_.readMatrixRows(kFeaturesPrefix + d, n, static_cast<long>(k), first, count, out.data());
}

void FeatureStoreReader::verify(const std::string& d, long rows_per_read) const {
  const Eigen::Index k = dim(d);
  const auto n = static_cast<long>(metadata_.frames.size());
  const long r = std::max(1L, std::min(rows_per_read, std::max(n, 1L)));
  std::vector<float> buffer(static_cast<std::size_t>(r) * static_cast<std::size_t>(k));
  archive_.verifyMatrix(kFeaturesPrefix + d, n, static_cast<long>(k), r, buffer.data());
}

void FeatureStore::exportLibsvm(const std::string& path, const std::vector<std::string>& descriptors,
                                bool instance_labels) const {
  for (const auto& d : descriptors)
    if (!features.count(d)) throw std::invalid_argument("export: the store has no descriptor " + d);
  std::vector<std::string> classes;
  for (const auto& f : frames) classes.push_back(instance_labels ? f.instanceName() : f.category);
  std::sort(classes.begin(), classes.end(), frames::naturalLess);
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  std::ostringstream out, cls;
  out.precision(9);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string label = instance_labels ? frames[i].instanceName() : frames[i].category;
    out << (std::lower_bound(classes.begin(), classes.end(), label, frames::naturalLess) - classes.begin()) + 1;
    long offset = 0;
    for (const auto& d : descriptors) {
      const Eigen::MatrixXf& m = features.at(d);
      for (Eigen::Index k = 0; k < m.rows(); ++k)
        if (m(k, static_cast<Eigen::Index>(i)) != 0.f) out << ' ' << offset + k + 1 << ':' << m(k, static_cast<Eigen::Index>(i));
      offset += m.rows();
    }
    out << '\n';
  }
  for (std::size_t k = 0; k < classes.size(); ++k) cls << k + 1 << ' ' << classes[k] << '\n';
  io::writeFileAtomically(path, out.str());
  io::writeFileAtomically(path + ".classes", cls.str());
}

}  // namespace kdes::pipeline
