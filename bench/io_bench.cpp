// Loading and back-projecting one real frame, against loading the dataset's own PCD of
// the same frame with PCL (what a user would otherwise do to get a cloud); the archive
// checksum of a 64 MiB float matrix entry, format version 2 (XXH3-64) against version 1
// (FNV-1a 64, the baseline); and writing archives: the committed version-2 model, codebooks
// and feature store (test/data/format/v2) saved whole by ModelArchive::save, and a 64 MiB
// matrix streamed by ModelArchiveWriter, each to a file beside the system's temporary
// folder (atomic: temporary, fsync, rename; the fsync is part of the figure).
//   build/bench/bench_io --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>

#include "kdes/geometry/back_projection.h"
#include "kdes/io/model_archive.h"
#include "kdes/io/model_archive_writer.h"
#include "kdes/frames/rgbd_frame.h"
#include "shared_data.h"

namespace fs = std::filesystem;

static fs::path sampleDir() { return kdes::bench::sharedDir() / "data"; }

static kdes::frames::FramePaths frame() {
  return kdes::frames::FramePaths::forCrop((sampleDir() / "rgbd-object-sample/cap/cap_1").string(), "cap_1_1_1");
}

static void BM_LoadFrame(benchmark::State& st) {
  const auto p = frame();
  if (!fs::exists(p.depth)) return st.SkipWithError(kdes::bench::sharedDataAbsent(p.depth).c_str());
  for (auto _ : st) benchmark::DoNotOptimize(kdes::frames::loadFrame(p));
}
BENCHMARK(BM_LoadFrame)->Unit(benchmark::kMillisecond);

static void BM_LoadAndBackProject(benchmark::State& st) {
  const auto p = frame();
  if (!fs::exists(p.depth)) return st.SkipWithError(kdes::bench::sharedDataAbsent(p.depth).c_str());
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (auto _ : st) {
    const auto f = kdes::frames::loadFrame(p);
    kdes::geometry::backProject(f, kdes::geometry::Intrinsics(), cloud);
    benchmark::DoNotOptimize(cloud.points.data());
  }
  st.counters["points"] = static_cast<double>(cloud.size());
}
BENCHMARK(BM_LoadAndBackProject)->Unit(benchmark::kMillisecond);

static void BM_BackProjectOnly(benchmark::State& st) {
  const auto p = frame();
  if (!fs::exists(p.depth)) return st.SkipWithError(kdes::bench::sharedDataAbsent(p.depth).c_str());
  const auto f = kdes::frames::loadFrame(p);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (auto _ : st) {
    kdes::geometry::backProject(f, kdes::geometry::Intrinsics(), cloud);
    benchmark::DoNotOptimize(cloud.points.data());
  }
}
BENCHMARK(BM_BackProjectOnly)->Unit(benchmark::kMillisecond);

// Baseline: the dataset's ASCII PCD of the same frame through pcl::io::loadPCDFile.
static void BM_Baseline_PclLoadDatasetPcd(benchmark::State& st) {
  const fs::path pcd = sampleDir() / "rgbd-object-pcd-sample/cap/cap_1/cap_1_1_1.pcd";
  if (!fs::exists(pcd)) return st.SkipWithError(kdes::bench::sharedDataAbsent(pcd).c_str());
  pcl::PCLPointCloud2 cloud;
  for (auto _ : st) {
    pcl::io::loadPCDFile(pcd.string(), cloud);
    benchmark::DoNotOptimize(cloud.data.data());
  }
}
BENCHMARK(BM_Baseline_PclLoadDatasetPcd)->Unit(benchmark::kMillisecond);

// One 64 MiB matrix_f32 entry (a 1,200-frame spin block of a feature store), hashed
// as load() and the streaming writer hash it; bytes/s is the checksum's throughput.
static void BM_ArchiveHash(benchmark::State& st) {
  const int version = static_cast<int>(st.range(0));
  kdes::io::ModelArchive::Entry e;
  e.kind = kdes::io::ModelArchive::EntryKind::MatrixF32;
  e.shape = {1u << 12, 1u << 12};
  e.f32.resize(std::size_t{1} << 24);
  for (std::size_t i = 0; i < e.f32.size(); ++i) e.f32[i] = static_cast<float>(i % 1000) * 1e-3f;
  for (auto _ : st) benchmark::DoNotOptimize(kdes::io::ModelArchive::entryChecksum("features/spin", e, version));
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(e.f32.size() * 4));
  st.SetLabel(version == 1 ? "v1 FNV-1a 64 (baseline)" : "v2 XXH3-64");
}
BENCHMARK(BM_ArchiveHash)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

/// A folder of this process below the system's temporary folder, removed at exit.
static const fs::path& writeDir() {
  static const struct Dir {
    fs::path p = fs::temp_directory_path() / ("kdes_bench_io_" + std::to_string(::getpid()));
    Dir() { fs::create_directories(p); }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } dir;
  return dir.p;
}

// One committed version-2 file (0: model.h5, 1: codebooks.h5, 2: features.h5), loaded
// once, saved whole over the same target on each iteration.
static void BM_SaveArchive(benchmark::State& st) {
  static const char* const names[] = {"model.h5", "codebooks.h5", "features.h5"};
  const fs::path src = fs::path(KDES_SOURCE_DIR) / "test/data/format/v2" / names[st.range(0)];
  if (!fs::exists(src)) return st.SkipWithError("test/data/format/v2 absent");
  const auto archive = kdes::io::ModelArchive::load(src.string());
  const std::string out = (writeDir() / names[st.range(0)]).string();
  for (auto _ : st) archive.save(out);
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(fs::file_size(out)));
  st.SetLabel(std::string(names[st.range(0)]) + ", " + std::to_string(archive.size()) + " entries");
}
BENCHMARK(BM_SaveArchive)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// A 4096 x 4096 matrix_f32 (64 MiB) streamed in blocks of 256 rows.
static void BM_StreamMatrix(benchmark::State& st) {
  const std::size_t rows = 1u << 12, cols = 1u << 12, block = 256;
  std::vector<float> v(block * cols);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i % 1000) * 1e-3f;
  const std::string out = (writeDir() / "streamed.h5").string();
  for (auto _ : st) {
    kdes::io::ModelArchiveWriter w(out);
    w.declareMatrix("features/spin", kdes::io::ModelArchive::EntryKind::MatrixF32, rows, cols);
    w.open();
    for (std::size_t r = 0; r < rows; r += block) w.writeRows("features/spin", r, block, v.data());
    w.commit();
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(rows * cols * 4));
}
BENCHMARK(BM_StreamMatrix)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
