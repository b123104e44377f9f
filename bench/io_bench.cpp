// Loading and back-projecting one real frame, against loading the dataset's own PCD of
// the same frame with PCL (what a user would otherwise do to get a cloud); and the
// archive checksum of a 64 MiB float matrix entry, format version 2 (XXH3-64) against
// version 1 (FNV-1a 64, the baseline).
//   build/bench/bench_io --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>

#include "kdes/geometry/back_projection.h"
#include "kdes/io/model_archive.h"
#include "kdes/frames/rgbd_frame.h"

namespace fs = std::filesystem;

static fs::path sampleDir() { return fs::path(KDES_SHARED_DIR) / "data"; }

static kdes::frames::FramePaths frame() {
  return kdes::frames::FramePaths::forCrop((sampleDir() / "rgbd-object-sample/cap/cap_1").string(), "cap_1_1_1");
}

static void BM_LoadFrame(benchmark::State& st) {
  const auto p = frame();
  if (!fs::exists(p.depth)) return st.SkipWithError("shared data absent");
  for (auto _ : st) benchmark::DoNotOptimize(kdes::frames::loadFrame(p));
}
BENCHMARK(BM_LoadFrame)->Unit(benchmark::kMillisecond);

static void BM_LoadAndBackProject(benchmark::State& st) {
  const auto p = frame();
  if (!fs::exists(p.depth)) return st.SkipWithError("shared data absent");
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
  if (!fs::exists(p.depth)) return st.SkipWithError("shared data absent");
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
  if (!fs::exists(pcd)) return st.SkipWithError("shared data absent");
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

BENCHMARK_MAIN();
