// Cloud kernel descriptor speed on real crops of rgbd-object-sample: SizeKDES, KPCAShape,
// SpinKDES (normals given) and DepthNormalEstimation, on the median-size crop and the crop
// closest to 150 x 150 (same selection as bench_covariance: every 10th frame) and an exact
// 150 x 150 crop (centre of cap_1_1_1), one thread
// and all, on the package's dense grid keypoints. Baselines in the same run, on the same
// cloud: PCL's FPFHEstimationOMP (radius 5 cm, same keypoints, same normals, full cloud
// as surface) and NormalEstimationOMP (radius 2 cm, every point), kd-tree built per call
// as a PCL user would. Before the timings, the agreement of DepthNormalEstimation with
// NormalEstimationOMP and IntegralImageNormalEstimation is printed (angles, degrees).
//   bench_features --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <omp.h>
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <vector>

#include "kdes/features/depth_normals.h"
#include "kdes/features/kpca_shape.h"
#include "kdes/features/size_kdes.h"
#include "kdes/features/spin_kdes.h"
#include "kdes/geometry/back_projection.h"
#include "kdes/frames/dataset.h"

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;
using Normals = pcl::PointCloud<pcl::Normal>;

struct Crop {
  std::string name;
  Cloud::Ptr cloud;
  Normals::Ptr normals;
  pcl::IndicesPtr keypoints;  // the dense grid's valid reference pixels
};

struct Crops {
  std::vector<Crop> crops;  // [0] median size, [1] closest to 150 x 150, [2] 150 x 150 centre of cap_1_1_1
  bool ok = false;
};

Crop makeCrop(const kdes::frames::RGBDFrame& fr) {
  Crop c;
  c.name = fr.id.name() + " (" + std::to_string(fr.width()) + "x" + std::to_string(fr.height()) + ")";
  c.cloud.reset(new Cloud);
  kdes::geometry::backProject(fr, kdes::geometry::Intrinsics(), *c.cloud);
  kdes::DepthNormalEstimation<pcl::PointXYZRGB> ne;
  ne.setInputCloud(c.cloud);
  c.normals.reset(new Normals);
  ne.compute(*c.normals);
  kdes::SizeKDES<pcl::PointXYZRGB> s;
  s.setInputCloud(c.cloud);
  pcl::PointCloud<kdes::SizeKDESSignature50> out;
  s.compute(out);
  c.keypoints.reset(new pcl::Indices(s.getKeypointIndices().begin(), s.getKeypointIndices().end()));
  return c;
}

void printNormalAgreement(const Crop& c) {
  pcl::NormalEstimationOMP<pcl::PointXYZRGB, pcl::Normal> omp;
  omp.setInputCloud(c.cloud);
  omp.setRadiusSearch(0.02);
  Normals a;
  omp.compute(a);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZRGB, pcl::Normal> ii;
  ii.setNormalEstimationMethod(ii.COVARIANCE_MATRIX);
  ii.setRectSize(11, 11);
  ii.setInputCloud(c.cloud);
  Normals b;
  ii.compute(b);
  for (int which = 0; which < 2; ++which) {
    const Normals& o = which ? b : a;
    std::vector<double> deg;
    for (std::size_t i = 0; i < o.size(); ++i) {
      const auto& n = (*c.normals)[i];
      if (!std::isfinite(n.normal_x) || !std::isfinite(o[i].normal_x)) continue;
      const double d = std::fabs(n.getNormalVector3fMap().dot(o[i].getNormalVector3fMap()));
      deg.push_back(std::acos(std::min(1.0, d)) * 180.0 / M_PI);
    }
    std::sort(deg.begin(), deg.end());
    if (deg.empty()) continue;
    std::fprintf(stderr, "normals %s vs %s: %zu pixels, median %.2f deg, 90%% %.2f deg, mean %.2f deg\n",
                 c.name.c_str(), which ? "IntegralImage(COVARIANCE_MATRIX, 11x11)" : "NormalEstimationOMP(r=2cm)",
                 deg.size(), deg[deg.size() / 2], deg[deg.size() * 9 / 10],
                 std::accumulate(deg.begin(), deg.end(), 0.0) / deg.size());
  }
}

const Crops& crops() {
  static Crops c = [] {
    Crops out;
    const std::filesystem::path root = std::filesystem::path(KDES_SHARED_DIR) / "data" / "rgbd-object-sample";
    if (!std::filesystem::exists(root)) return out;
    const auto ds = kdes::frames::Dataset::scan(root.string());
    kdes::frames::DatasetFilter f;
    f.subsample = 10;
    const auto sub = ds.filtered(f);
    std::vector<std::pair<int, std::size_t>> areas;
    std::size_t best150 = 0;
    double best150_err = 1e300;
    for (std::size_t i = 0; i < sub.size(); ++i) {
      const auto fr = sub.load(i);
      areas.push_back({fr.width() * fr.height(), i});
      const double err = std::abs(fr.width() - 150.0) + std::abs(fr.height() - 150.0);
      if (err < best150_err) best150_err = err, best150 = i;
    }
    if (areas.empty()) return out;
    std::sort(areas.begin(), areas.end());
    out.crops.push_back(makeCrop(sub.load(areas[areas.size() / 2].second)));
    out.crops.push_back(makeCrop(sub.load(best150)));
    // An exact 150 x 150 crop: the centre of cap_1_1_1 (217 x 156), object surface throughout.
    for (std::size_t i = 0; i < ds.size(); ++i)
      if (ds.entries()[i].id.name() == "cap_1_1_1") {
        auto fr = ds.load(i);
        const cv::Rect roi((fr.width() - 150) / 2, (fr.height() - 150) / 2, 150, 150);
        fr.depth = fr.depth(roi).clone();
        if (!fr.color.empty()) fr.color = fr.color(roi).clone();
        if (!fr.mask.empty()) fr.mask = fr.mask(roi).clone();
        fr.top_left += roi.tl();
        out.crops.push_back(makeCrop(fr));
        out.crops.back().name = "cap_1_1_1 centre (150x150)";
      }
    for (const auto& cr : out.crops) {
      std::fprintf(stderr, "crop %s: %zu keypoints\n", cr.name.c_str(), cr.keypoints->size());
      printNormalAgreement(cr);
    }
    out.ok = true;
    return out;
  }();
  return c;
}

const Crop* crop(benchmark::State& state) {
  const auto& c = crops();
  if (!c.ok) {
    state.SkipWithError("shared data not present");
    return nullptr;
  }
  const Crop& cr = c.crops[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(cr.name + (state.range(1) == 1 ? " 1 thread" : " all threads"));
  return &cr;
}

unsigned threadsOf(benchmark::State& state) { return static_cast<unsigned>(state.range(1) == 1 ? 1 : 0); }

void BM_SizeKDES(benchmark::State& state) {
  const Crop* c = crop(state);
  if (!c) return;
  kdes::SizeKDES<pcl::PointXYZRGB> f;
  f.setInputCloud(c->cloud);
  f.setNumberOfThreads(threadsOf(state));
  pcl::PointCloud<kdes::SizeKDESSignature50> out;
  f.compute(out);  // learn/cache the projection and table outside the timing
  for (auto _ : state) {
    f.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}

void BM_KPCAShape(benchmark::State& state) {
  const Crop* c = crop(state);
  if (!c) return;
  kdes::KPCAShape<pcl::PointXYZRGB> f;
  f.setInputCloud(c->cloud);
  f.setNumberOfThreads(threadsOf(state));
  pcl::PointCloud<kdes::KPCAShapeSignature50> out;
  for (auto _ : state) {
    f.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}

void BM_SpinKDES(benchmark::State& state) {
  const Crop* c = crop(state);
  if (!c) return;
  kdes::SpinKDES<pcl::PointXYZRGB, pcl::Normal> f;
  f.setInputCloud(c->cloud);
  f.setInputNormals(c->normals);
  f.setNumberOfThreads(threadsOf(state));
  pcl::PointCloud<kdes::SpinKDESSignature200> out;
  f.compute(out);
  for (auto _ : state) {
    f.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}

void BM_DepthNormalEstimation(benchmark::State& state) {
  const Crop* c = crop(state);
  if (!c) return;
  kdes::DepthNormalEstimation<pcl::PointXYZRGB> ne;
  ne.setInputCloud(c->cloud);
  ne.setNumberOfThreads(threadsOf(state));
  Normals out;
  for (auto _ : state) {
    ne.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}

void BM_PCL_NormalEstimationOMP(benchmark::State& state) {
  const Crop* c = crop(state);
  if (!c) return;
  pcl::NormalEstimationOMP<pcl::PointXYZRGB, pcl::Normal> ne(threadsOf(state));
  ne.setRadiusSearch(0.02);
  Normals out;
  for (auto _ : state) {
    ne.setInputCloud(c->cloud);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZRGB>::Ptr(new pcl::search::KdTree<pcl::PointXYZRGB>));
    ne.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}

void BM_PCL_IntegralImageNormal(benchmark::State& state) {
  const Crop* c = crop(state);
  if (!c) return;
  if (state.range(1) != 1) {
    state.SkipWithError("single-threaded in PCL");
    return;
  }
  pcl::IntegralImageNormalEstimation<pcl::PointXYZRGB, pcl::Normal> ii;
  ii.setNormalEstimationMethod(ii.COVARIANCE_MATRIX);
  ii.setRectSize(11, 11);
  Normals out;
  for (auto _ : state) {
    ii.setInputCloud(c->cloud);
    ii.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}

void BM_PCL_FPFHEstimationOMP(benchmark::State& state) {
  const Crop* c = crop(state);
  if (!c) return;
  pcl::FPFHEstimationOMP<pcl::PointXYZRGB, pcl::Normal, pcl::FPFHSignature33> fpfh(threadsOf(state));
  fpfh.setRadiusSearch(0.05);
  pcl::PointCloud<pcl::FPFHSignature33> out;
  for (auto _ : state) {
    fpfh.setInputCloud(c->cloud);
    fpfh.setInputNormals(c->normals);
    fpfh.setIndices(c->keypoints);
    fpfh.setSearchMethod(pcl::search::KdTree<pcl::PointXYZRGB>::Ptr(new pcl::search::KdTree<pcl::PointXYZRGB>));
    fpfh.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}

void Args(benchmark::internal::Benchmark* b) {
  for (int crop = 0; crop < static_cast<int>(crops().crops.size()); ++crop)
    for (int threads : {1, 0}) b->Args({crop, threads});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_SizeKDES)->Apply(Args);
BENCHMARK(BM_KPCAShape)->Apply(Args);
BENCHMARK(BM_SpinKDES)->Apply(Args);
BENCHMARK(BM_DepthNormalEstimation)->Apply(Args);
BENCHMARK(BM_PCL_NormalEstimationOMP)->Apply(Args);
BENCHMARK(BM_PCL_IntegralImageNormal)->Apply(Args);
BENCHMARK(BM_PCL_FPFHEstimationOMP)->Apply(Args);

}  // namespace

BENCHMARK_MAIN();
