// Throughput of the whole per-frame pipeline: every descriptor of `all` (eight EMK-pooled
// kernel descriptors + the covariance descriptor) and EMK pooling, on real frames of the
// shared RGB-D object sample (every 20th frame of apple_1 and ball_1, loaded into memory
// first: loading is not timed). Codebooks (1000 words) are learned once in the setup from
// a seeded sample of 50 of those frames (40 descriptors per frame, 10 Lloyd iterations:
// codebook quality does not change the cost of pooling).
//
// One benchmark iteration = all frames. Frames run in parallel with OpenMP exactly as
// runExtraction does (schedule(dynamic, 1)); the process CPU time is measured
// (MeasureProcessCPUTime), so "CPU" is the total CPU of all threads. Counters:
//   frames_per_s        frames / wall second
//   cpu_ms_per_frame    process CPU time per frame (one core's cost of a frame)
// BM_Descriptor/<type> times one descriptor (extraction + its pooling) per frame on one
// thread; BM_PoolOnly/<type> the pooling alone (descriptors precomputed).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "kdes/frames/dataset.h"
#include "kdes/pipeline/config.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/extractor.h"

namespace {

namespace kp = kdes::pipeline;

std::string sampleRoot() {
  if (const char* e = std::getenv("KDES_SHARED_DATA")) return std::string(e) + "/rgbd-object-sample";
  return "/work/shared/data/rgbd-object-sample";
}

struct Setup {
  kp::PipelineConfig config;
  std::vector<kdes::frames::RGBDFrame> frames;
  std::unique_ptr<kp::FeatureExtractor> all;
  bool ok = false;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup r;
    if (!std::filesystem::exists(sampleRoot())) return r;
    kdes::frames::DatasetFilter f;
    f.instances = {"apple_1", "ball_1"};
    f.subsample = 20;
    const kdes::frames::Dataset ds = kdes::frames::Dataset::scan(sampleRoot()).filtered(f);
    r.config.codebook.words = 1000;
    r.config.codebook.max_frames = 50;
    r.config.codebook.samples_per_frame = 40;
    r.config.codebook.iterations = 10;
    const auto& types = kp::allDescriptorTypes();
    kp::LocalExtractor local(r.config, types);
    kp::CodebookOptions co;
    co.threads = 2;
    co.log = [](const std::string&) {};
    const std::clock_t c0 = std::clock();
    kp::Codebooks books = kp::learnCodebooks(ds, local, co);
    std::cerr << "setup: codebooks for " << books.size() << " types from 50 frames, "
              << double(std::clock() - c0) / CLOCKS_PER_SEC << " s CPU\n";
    r.all = std::make_unique<kp::FeatureExtractor>(r.config, types, std::move(books));
    for (std::size_t i = 0; i < ds.size(); ++i) r.frames.push_back(ds.load(i));
    std::cerr << "setup: " << r.frames.size() << " frames (every 20th of apple_1, ball_1)\n";
    r.ok = true;
    return r;
  }();
  return s;
}

void runFrames(benchmark::State& state, const kp::FeatureExtractor& fx, int threads) {
  const Setup& s = setup();
  const long n = static_cast<long>(s.frames.size());
  std::vector<std::size_t> dims(static_cast<std::size_t>(n));
  for (auto _ : state) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (long i = 0; i < n; ++i) {
      std::size_t d = 0;
      try {
        const auto feats = fx(s.frames[static_cast<std::size_t>(i)]);
        for (const auto& kv : feats) d += static_cast<std::size_t>(kv.second.size());
      } catch (const std::exception&) {
        d = 0;  // an undescribable frame (counted in the label)
      }
      dims[static_cast<std::size_t>(i)] = d;
    }
    benchmark::DoNotOptimize(dims.data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  long failed = 0;
  for (std::size_t d : dims) failed += d == 0;
  state.SetLabel(std::to_string(n) + " frames (" + std::to_string(failed) + " failed), " + std::to_string(threads) + " thread(s), dims " +
                 std::to_string(dims.empty() ? 0 : dims[0]));
}

void BM_PipelineAll(benchmark::State& state) {
  const Setup& s = setup();
  if (!s.ok) {
    state.SkipWithError("shared sample absent");
    return;
  }
  runFrames(state, *s.all, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_PipelineAll)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1)
    ->MeasureProcessCPUTime()->UseRealTime();

void BM_Descriptor(benchmark::State& state) {
  const Setup& s = setup();
  if (!s.ok) {
    state.SkipWithError("shared sample absent");
    return;
  }
  const kp::DescriptorType t = kp::allDescriptorTypes()[static_cast<std::size_t>(state.range(0))];
  kp::Codebooks one;
  if (kp::isPooled(t)) one.emplace(t, s.all->codebooks().at(t));
  const kp::FeatureExtractor fx(s.config, {t}, std::move(one));
  runFrames(state, fx, 1);
}
BENCHMARK(BM_Descriptor)->DenseRange(0, 8)->Unit(benchmark::kMillisecond)->Iterations(1)
    ->MeasureProcessCPUTime()->UseRealTime();

void BM_PoolOnly(benchmark::State& state) {
  const Setup& s = setup();
  if (!s.ok) {
    state.SkipWithError("shared sample absent");
    return;
  }
  const kp::DescriptorType t = kp::allDescriptorTypes()[static_cast<std::size_t>(state.range(0))];
  const kp::LocalExtractor local(s.config, {t});
  std::vector<kdes::LocalDescriptors> ds;
  for (const auto& f : s.frames) ds.push_back(local.extract(f).local.at(t));
  const auto& emk = s.all->codebooks().at(t);
  for (auto _ : state)
    for (const auto& d : ds) benchmark::DoNotOptimize(emk.pool(d));
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(ds.size()), benchmark::Counter::kIsIterationInvariantRate);
  long nd = 0;
  for (const auto& d : ds) nd += d.size();
  state.SetLabel(kp::descriptorName(t) + ", " + std::to_string(nd / static_cast<long>(ds.size())) +
                 " descriptors/frame, dim " + std::to_string(ds.empty() ? 0 : ds[0].dim()));
}
BENCHMARK(BM_PoolOnly)->DenseRange(0, 7)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
