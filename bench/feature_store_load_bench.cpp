// Peak memory and time of loading a feature store: the selective load
// (FeatureStore::load(path, descriptors): HDF5 reads each chosen matrix into its Eigen
// storage) against the load before it (io::ModelArchive::load of every entry, then each
// features/<name> matrix copied into an Eigen::MatrixXf). Peak RSS is per process, so
// each load is its own run; measure with /usr/bin/time -v:
//   bench_feature_store_load write store.h5 6000 7000   # 9 descriptors x 6000 frames x 7000 floats
//   /usr/bin/time -v bench_feature_store_load load store.h5 old        # all nine, as before
//   /usr/bin/time -v bench_feature_store_load load store.h5 new spin   # one descriptor
// "old" reproduces the previous FeatureStore::load step by step, including the second
// hashing pass the previous ModelArchive::load made over every entry for its root checksum.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "kdes/io/model_archive.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/feature_store.h"

using namespace kdes;

namespace {

int usage() {
  std::cerr << "usage: bench_feature_store_load write PATH FRAMES DIM\n"
               "       bench_feature_store_load load PATH old|new [DESCRIPTOR]\n";
  return 1;
}

// A store of every descriptor, dim x frames each, random values.
void writeStore(const std::string& path, long frames, long dim) {
  pipeline::FeatureStore s;
  for (long i = 0; i < frames; ++i)
    s.frames.push_back(
        {"cat" + std::to_string(i % 51), 1 + static_cast<int>(i % 5), 1, static_cast<int>(i + 1)});
  std::string names;
  for (auto t : pipeline::allDescriptorTypes()) {
    s.features[pipeline::descriptorName(t)] = Eigen::MatrixXf::Random(dim, frames);
    names += (names.empty() ? "" : ",") + pipeline::descriptorName(t);
  }
  s.config = {{"descriptors", names}};
  s.saveAndRelease(path);
}

// FeatureStore::load before the selective reads: the whole archive in memory, then copies.
pipeline::FeatureStore oldLoad(const std::string& path, const std::string& only) {
  const io::ModelArchive a = io::ModelArchive::load(path);
  for (const auto& name : a.names("features/")) {  // the previous load hashed each entry twice
    const auto& e = a.matrixEntry(name, io::ModelArchive::EntryKind::MatrixF32, -1, -1);
    if (io::ModelArchive::entryChecksum(name, e) == 0) std::puts("(zero checksum)");
  }
  pipeline::FeatureStore s;
  const auto cats = a.getStrings("frames/category");
  const long n = static_cast<long>(cats.size());
  const auto inst = a.getInts("frames/instance", n), video = a.getInts("frames/video", n),
             frame = a.getInts("frames/frame", n);
  for (long i = 0; i < n; ++i) s.frames.push_back({cats[i], inst[i], video[i], frame[i]});
  for (const auto& name : a.names("features/")) {
    const auto& e = a.matrixEntry(name, io::ModelArchive::EntryKind::MatrixF32, n, -1);
    s.features[name.substr(9)] =
        Eigen::Map<const Eigen::MatrixXf>(e.f32.data(), static_cast<Eigen::Index>(e.shape[1]), n);
  }
  s.failed_frames = a.getStrings("failures/frames");
  s.failure_reasons = a.getStrings("failures/reasons");
  s.config = a.getJson("config");
  if (!only.empty())  // kdes_train then used the chosen descriptors only
    for (auto it = s.features.begin(); it != s.features.end();)
      it = it->first == only ? std::next(it) : s.features.erase(it);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return usage();
  const std::string cmd = argv[1], path = argv[2];
  if (cmd == "write" && argc == 5) {
    writeStore(path, std::atol(argv[3]), std::atol(argv[4]));
    return 0;
  }
  if (cmd != "load" || argc > 5) return usage();
  const std::string mode = argv[3], only = argc == 5 ? argv[4] : "";
  const auto t0 = std::chrono::steady_clock::now();
  pipeline::FeatureStore s;
  if (mode == "old")
    s = oldLoad(path, only);
  else if (mode == "new")
    s = pipeline::FeatureStore::load(
        path, only.empty() ? std::vector<std::string>{} : std::vector<std::string>{only});
  else
    return usage();
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double sum = 0, bytes = 0;
  for (const auto& [name, m] : s.features) {
    sum += static_cast<double>(m.sum());
    bytes += static_cast<double>(m.size()) * sizeof(float);
  }
  std::printf(
      "%s load of %s: %zu frames, %zu descriptor(s), %.1f MiB of features, %.3f s (value sum "
      "%.6g)\n",
      mode.c_str(), path.c_str(), s.size(), s.features.size(), bytes / (1 << 20), sec, sum);
  return 0;
}
