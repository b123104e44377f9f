// Covariance descriptor speed on real crops of rgbd-object-sample: per-point features
// (normals and curvatures dominate) and covariance + log, for PCN and PCIMIDNKk, on the
// median-size crop, the crop closest to 150 x 150, the largest and a 150 x 150 cut of it,
// one thread and all. Baseline in
// the same run: PCL's NormalEstimationOMP (radius 2 cm, kd-tree) on the same object cloud.
//   bench_covariance --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "kdes/features/covariance_descriptor.h"
#include "kdes/features/covariance_estimation.h"
#include "kdes/geometry/back_projection.h"
#include "kdes/frames/dataset.h"

namespace {

struct Crops {
  std::vector<kdes::frames::RGBDFrame>
      frames;  // [0] median size, [1] closest to 150 x 150, [2] largest, [3] 150 x 150 cut of [2]
  bool ok = false;
};

const Crops& crops() {
  static Crops c = [] {
    Crops out;
    const std::filesystem::path root =
        std::filesystem::path(KDES_SHARED_DIR) / "data" / "rgbd-object-sample";
    if (!std::filesystem::exists(root)) return out;
    const auto ds = kdes::frames::Dataset::scan(root.string());
    // Every 10th frame of each video plus the frames of the small instances (cereal_box,
    // cap, ... hold the larger crops).
    kdes::frames::DatasetFilter f;
    f.subsample = 10;
    kdes::frames::Dataset sub = ds.filtered(f);
    std::vector<kdes::frames::DatasetEntry> entries = sub.entries();
    for (const char* inst : {"bowl_1", "cap_1", "cell_phone_1", "cereal_box_1", "coffee_mug_1",
                             "food_box_1", "pliers_1", "soda_can_1"}) {
      kdes::frames::DatasetFilter g;
      g.instances = {inst};
      const kdes::frames::Dataset one = ds.filtered(g);
      for (const auto& e : one.entries())
        if (e.id.frame % 10 != 1) entries.push_back(e);  // the 1st is already in `sub`
    }
    std::vector<std::pair<int, std::size_t>> areas;
    std::size_t best150 = 0;
    double best150_err = 1e300;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const auto fr = kdes::frames::loadFrame(entries[i].paths);
      if (!fr.hasColor()) continue;
      areas.push_back({fr.width() * fr.height(), i});
      const double err = std::abs(fr.width() - 150.0) + std::abs(fr.height() - 150.0);
      if (err < best150_err) {
        best150_err = err;
        best150 = i;
      }
    }
    if (areas.empty()) return out;
    std::sort(areas.begin(), areas.end());
    out.frames.push_back(kdes::frames::loadFrame(entries[areas[areas.size() / 2].second].paths));
    out.frames.push_back(kdes::frames::loadFrame(entries[best150].paths));
    out.frames.push_back(kdes::frames::loadFrame(entries[areas.back().second].paths));
    // [3]: a 150 x 150 cut from the centre of the largest crop (the image benchmarks' choice).
    const auto& big = out.frames.back();
    if (big.width() >= 150 && big.height() >= 150) {
      const cv::Rect roi((big.width() - 150) / 2, (big.height() - 150) / 2, 150, 150);
      kdes::frames::RGBDFrame cut = big;
      cut.color = big.color(roi).clone();
      cut.depth = big.depth(roi).clone();
      cut.mask = big.mask(roi).clone();
      cut.top_left = big.top_left + roi.tl();
      out.frames.push_back(cut);
    } else {
      out.frames.push_back(big);
    }
    for (const auto& fr : out.frames)
      std::fprintf(stderr, "crop %s: %d x %d\n", fr.id.name().c_str(), fr.width(), fr.height());
    out.ok = true;
    return out;
  }();
  return c;
}

const char* kSets[] = {"PCN", "PCIMIDNKk"};

int threadsArg(int64_t a) { return a == 0 ? omp_get_max_threads() : static_cast<int>(a); }

void setLabel(benchmark::State& st, const kdes::frames::RGBDFrame& fr, const char* set, int threads) {
  st.SetLabel(std::string(set) + " " + std::to_string(fr.width()) + "x" +
              std::to_string(fr.height()) + " t" + std::to_string(threads));
}

// args: crop (0 median, 1 closest to 150x150, 2 largest, 3 150x150 cut), set (0 PCN, 1 PCIMIDNKk),
// threads (0 = all)
void BM_CovFeatures(benchmark::State& st) {
  if (!crops().ok) return st.SkipWithError("shared data absent");
  const auto& fr = crops().frames[static_cast<std::size_t>(st.range(0))];
  const auto set = kdes::CovarianceFeatureSet::parse(kSets[st.range(1)]);
  kdes::CovariancePointFeatureOptions o;
  o.num_threads = threadsArg(st.range(2));
  pcl::PointCloud<kdes::CovariancePointFeatures> cloud;
  for (auto _ : st) {
    kdes::computeCovariancePointFeatures(fr, set, cloud, o);
    benchmark::DoNotOptimize(cloud.points.data());
  }
  st.counters["points"] = static_cast<double>(cloud.size());
  setLabel(st, fr, kSets[st.range(1)], o.num_threads);
}

template <typename Sig>
void covLog(benchmark::State& st, const char* codes) {
  const auto& fr = crops().frames[static_cast<std::size_t>(st.range(0))];
  const auto set = kdes::CovarianceFeatureSet::parse(codes);
  pcl::PointCloud<kdes::CovariancePointFeatures>::Ptr cloud(
      new pcl::PointCloud<kdes::CovariancePointFeatures>);
  kdes::computeCovariancePointFeatures(fr, set, *cloud);
  kdes::CovarianceEstimation<kdes::CovariancePointFeatures, Sig> est;
  est.setInputCloud(cloud);
  est.setFeatureSet(set);
  est.setNumberOfThreads(1);
  pcl::PointCloud<Sig> out;
  for (auto _ : st) {
    est.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
  if (!est.getFailureReason().empty()) st.SkipWithError(est.getFailureReason().c_str());
  setLabel(st, fr, codes, 1);
}

// args: crop, set
void BM_CovLog(benchmark::State& st) {
  if (!crops().ok) return st.SkipWithError("shared data absent");
  if (st.range(1) == 0)
    covLog<kdes::CovarianceSignature45>(st, "PCN");
  else
    covLog<kdes::CovarianceSignature253>(st, "PCIMIDNKk");
}

// args: crop, set, threads: the whole computeCovarianceDescriptor call.
void BM_CovTotal(benchmark::State& st) {
  if (!crops().ok) return st.SkipWithError("shared data absent");
  const auto& fr = crops().frames[static_cast<std::size_t>(st.range(0))];
  kdes::CovarianceDescriptorOptions o;
  o.features.num_threads = threadsArg(st.range(2));
  for (auto _ : st) {
    Eigen::VectorXf v = kdes::computeCovarianceDescriptor(fr, kSets[st.range(1)], o);
    benchmark::DoNotOptimize(v.data());
  }
  setLabel(st, fr, kSets[st.range(1)], o.features.num_threads);
}

// Baseline: pcl::NormalEstimationOMP, radius 2 cm, kd-tree, normals at every object point
// (args: crop, threads). Tree building included, as a user of PCL would run it.
void BM_PclNormalEstimationOMP(benchmark::State& st) {
  if (!crops().ok) return st.SkipWithError("shared data absent");
  const auto& fr = crops().frames[static_cast<std::size_t>(st.range(0))];
  pcl::PointCloud<pcl::PointXYZRGB> organized;
  kdes::geometry::BackProjectionOptions bp;
  bp.apply_mask = true;
  kdes::geometry::backProject(fr, kdes::geometry::Intrinsics(), organized, bp);
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGB>);
  for (const auto& p : organized.points)
    if (std::isfinite(p.z)) cloud->push_back(p);
  const int threads = threadsArg(st.range(1));
  pcl::PointCloud<pcl::Normal> normals;
  for (auto _ : st) {
    pcl::NormalEstimationOMP<pcl::PointXYZRGB, pcl::Normal> ne(static_cast<unsigned>(threads));
    ne.setInputCloud(cloud);
    ne.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZRGB>::Ptr(new pcl::search::KdTree<pcl::PointXYZRGB>));
    ne.setRadiusSearch(0.02);
    ne.setViewPoint(0, 0, 0);
    ne.compute(normals);
    benchmark::DoNotOptimize(normals.points.data());
  }
  st.counters["points"] = static_cast<double>(cloud->size());
  st.SetLabel("NormalEstimationOMP r=2cm " + std::to_string(fr.width()) + "x" +
              std::to_string(fr.height()) + " t" + std::to_string(threads));
}

}  // namespace

BENCHMARK(BM_CovFeatures)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CovLog)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CovTotal)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PclNormalEstimationOMP)
    ->ArgsProduct({{0, 1, 2, 3}, {1, 0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
