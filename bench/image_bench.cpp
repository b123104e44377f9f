// Speed of the dense image kernel descriptors on real crops of ../shared/data.
//
//   bench_image [--benchmark_filter=...]
//
// Per descriptor per frame, one thread: the median-size crop of the shared sample and a
// 150 x 150 crop cut from a real frame; the baseline in the same run is the same
// descriptor with an explicit (dense) projection, i.e. the package's algorithm (full
// kernel map, then E times the map). "all threads": OpenMP over a batch of frames, one
// shared descriptor object. Counters: flops per frame (multiply-adds x 2, the fast path's
// count) and the achieved GFLOP/s.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "kdes/image/color_kdes.h"
#include "kdes/image/gradient_kdes.h"
#include "kdes/image/lbp_kdes.h"
#include "kdes/frames/rgbd_frame.h"

namespace fs = std::filesystem;
using namespace kdes;
using namespace kdes::image;

namespace {

const fs::path kSample = fs::path(KDES_SHARED_DIR) / "data" / "rgbd-object-sample";

struct Crops {
  frames::RGBDFrame median;       // median-size crop of the sample (every 7th frame scanned)
  cv::Mat depth150, color150;  // 150 x 150 cut from a large real frame
  std::vector<frames::RGBDFrame> batch;  // every 5th frame of apple_1 video 1
  bool ok = false;
};

const Crops& crops() {
  static const Crops c = [] {
    Crops c;
    if (!fs::exists(kSample)) return c;
    std::vector<std::pair<long, fs::path>> sizes;
    int k = 0;
    for (const auto& e : fs::recursive_directory_iterator(kSample)) {
      const std::string n = e.path().filename().string();
      if (n.size() < 14 || n.substr(n.size() - 14) != "_depthcrop.png" || (k++ % 7) != 0) continue;
      const cv::Mat d = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
      sizes.push_back({static_cast<long>(d.total()), e.path()});
    }
    std::sort(sizes.begin(), sizes.end());
    const fs::path med = sizes[sizes.size() / 2].second;
    const std::string stem = med.filename().string().substr(0, med.filename().string().size() - 14);
    c.median = frames::loadFrame(frames::FramePaths::forCrop(med.parent_path().string(), stem));
    const frames::RGBDFrame big =
        frames::loadFrame(frames::FramePaths::forCrop((kSample / "cereal_box" / "cereal_box_1").string(), "cereal_box_1_1_1"));
    const cv::Rect r((big.width() - 150) / 2, (big.height() - 150) / 2, 150, 150);
    c.depth150 = big.depth(r).clone();
    c.color150 = big.color(r).clone();
    for (int f = 1; f <= 200; f += 5)
      c.batch.push_back(frames::loadFrame(frames::FramePaths::forCrop((kSample / "apple" / "apple_1").string(),
                                                              "apple_1_1_" + std::to_string(f))));
    std::cerr << "median crop: " << stem << " " << c.median.width() << "x" << c.median.height() << " (of "
              << sizes.size() << " scanned); 150x150 from cereal_box_1_1_1; batch " << c.batch.size() << " frames\n";
    c.ok = true;
    return c;
  }();
  return c;
}

enum Input { kMedianDepth, kMedianRGB, k150Depth, k150RGB };

cv::Mat input(Input i) {
  const Crops& c = crops();
  switch (i) {
    case kMedianDepth: return c.median.depth;
    case kMedianRGB: return c.median.color;
    case k150Depth: return c.depth150;
    default: return c.color150;
  }
}

template <typename Kdes>
void runSingle(benchmark::State& state, const Kdes& kdes, Input in) {
  if (!crops().ok) {
    state.SkipWithError("shared data not present");
    return;
  }
  Eigen::setNbThreads(1);
  const cv::Mat im = input(in);
  LocalDescriptors out;
  kdes.compute(im, cv::Mat(), out);
  for (auto _ : state) {
    kdes.compute(im, cv::Mat(), out);
    benchmark::DoNotOptimize(out.values.data());
  }
  const double flops = kdes.flopsPerFrame(out.image_width, out.image_height);
  state.counters["patches"] = out.size();
  state.counters["MFLOP_per_frame"] = flops / 1e6;
  state.counters["GFLOPs"] = benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::to_string(im.cols) + "x" + std::to_string(im.rows));
}

template <typename Kdes>
Kdes dense(const Kdes& k) {
  Kdes d = k;
  d.setProjection(k.projection().E);
  return d;
}

ColorKDES nrgb() {
  ColorKDESParams p;
  p.variant = ColorVariant::NormalizedRGB;
  return ColorKDES(p);
}

#define KDES_SINGLE(name, obj, in)                                              \
  void name(benchmark::State& s) {                                              \
    static const auto k = obj;                                                  \
    runSingle(s, k, in);                                                        \
  }                                                                             \
  BENCHMARK(name)->Unit(benchmark::kMillisecond)

KDES_SINGLE(Gradient_Depth_Median, GradientKDES(), kMedianDepth);
KDES_SINGLE(Gradient_RGB_Median, GradientKDES(), kMedianRGB);
KDES_SINGLE(LBP_Depth_Median, LBPKDES(), kMedianDepth);
KDES_SINGLE(LBP_RGB_Median, LBPKDES(), kMedianRGB);
KDES_SINGLE(Color_RGB_Median, ColorKDES(), kMedianRGB);
KDES_SINGLE(Color_NRGB_Median, nrgb(), kMedianRGB);
KDES_SINGLE(Gradient_Depth_150, GradientKDES(), k150Depth);
KDES_SINGLE(Gradient_RGB_150, GradientKDES(), k150RGB);
KDES_SINGLE(LBP_Depth_150, LBPKDES(), k150Depth);
KDES_SINGLE(LBP_RGB_150, LBPKDES(), k150RGB);
KDES_SINGLE(Color_RGB_150, ColorKDES(), k150RGB);
KDES_SINGLE(Color_NRGB_150, nrgb(), k150RGB);
// Baseline: the package's algorithm (full 2500/6400/3125-entry maps, dense E product).
KDES_SINGLE(Baseline_Dense_Gradient_Depth_150, dense(GradientKDES()), k150Depth);
KDES_SINGLE(Baseline_Dense_LBP_Depth_150, dense(LBPKDES()), k150Depth);
KDES_SINGLE(Baseline_Dense_Color_RGB_150, dense(ColorKDES()), k150RGB);

// All threads over a batch of real frames (depth gradient + depth LBP + RGB gradient +
// RGB LBP + colour per frame); time per frame and per descriptor.
void Batch_AllThreads_FiveDescriptors(benchmark::State& state) {
  if (!crops().ok) {
    state.SkipWithError("shared data not present");
    return;
  }
  static const GradientKDES g;
  static const LBPKDES l;
  static const ColorKDES c;
  const auto& frames = crops().batch;
  const int n = static_cast<int>(frames.size());
  const int threads = omp_get_max_threads();
  for (auto _ : state) {
#pragma omp parallel for schedule(dynamic)
    for (int i = 0; i < n; ++i) {
      LocalDescriptors a, b, d, e, f;
      g.compute(frames[i].depth, cv::Mat(), a);
      l.compute(frames[i].depth, cv::Mat(), b);
      g.compute(frames[i].color, cv::Mat(), d);
      l.compute(frames[i].color, cv::Mat(), e);
      c.compute(frames[i].color, cv::Mat(), f);
      benchmark::DoNotOptimize(a.values.data());
    }
  }
  state.counters["threads"] = threads;
  state.counters["frames"] = n;
  state.counters["frames_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["descriptors_per_s"] = benchmark::Counter(5.0 * n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(Batch_AllThreads_FiveDescriptors)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
