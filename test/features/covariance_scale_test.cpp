// The covariance paper's scale-invariance experiment (Fehr et al., ICRA 2014): the same
// object seen from 0.6 to 2.4 m has log-Euclidean distances to itself clearly smaller
// than to other objects (paper: 0.104 on average to itself vs 0.204 to others).
// Frames from the synthetic renderer (kdes::synth::renderFrame, Kinect-like noise).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "kdes/features/covariance_descriptor.h"
#include "kdes/frames/dataset.h"
#include "kdes/synth/generator.h"
#include "kdes/synth/render.h"
#include "test_utils.h"

namespace {

struct ScaleStats {
  double self = 0, other = 0;
  int self_n = 0, other_n = 0;
  double max_self = 0, min_other = 1e300;
  double nn_same =
      0;  ///< fraction of descriptors whose nearest other descriptor is the same object
};

ScaleStats runScaleExperiment(const std::string& codes,
                              std::vector<double>* per_object_self = nullptr,
                              std::vector<double>* per_object_other = nullptr) {
  const auto objects = kdes::synth::defaultCatalogue(1, 1);
  const std::vector<double> distances = {0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4};
  std::vector<std::vector<Eigen::VectorXf>> desc(objects.size());
  for (std::size_t o = 0; o < objects.size(); ++o)
    for (std::size_t k = 0; k < distances.size(); ++k) {
      kdes::synth::CameraPose pose;
      pose.distance_m = distances[k];
      pose.elevation_deg = 30;
      pose.turntable_deg = 20;
      const auto frame = kdes::synth::renderFrame(objects[o], pose, 1000 * o + k);
      std::string why;
      desc[o].push_back(kdes::computeCovarianceDescriptor(frame, codes, {}, &why));
      EXPECT_TRUE(why.empty()) << objects[o].instanceName() << " at " << distances[k]
                               << " m: " << why;
    }
  ScaleStats s;
  if (per_object_self) per_object_self->assign(objects.size(), 0.0);
  if (per_object_other) per_object_other->assign(objects.size(), 0.0);
  for (std::size_t a = 0; a < objects.size(); ++a)
    for (std::size_t b = 0; b < objects.size(); ++b)
      for (std::size_t i = 0; i < distances.size(); ++i)
        for (std::size_t j = 0; j < distances.size(); ++j) {
          if (a == b && i >= j) continue;
          const double d = (desc[a][i] - desc[b][j]).norm();
          if (a == b) {
            s.self += d;
            ++s.self_n;
            s.max_self = std::max(s.max_self, d);
            if (per_object_self) (*per_object_self)[a] += d / 21.0;
          } else {
            s.other += d;
            ++s.other_n;
            s.min_other = std::min(s.min_other, d);
            if (per_object_other) (*per_object_other)[a] += d / (49.0 * (objects.size() - 1));
          }
        }
  int hits = 0, total = 0;
  for (std::size_t a = 0; a < objects.size(); ++a)
    for (std::size_t i = 0; i < distances.size(); ++i) {
      double best = 1e300;
      std::size_t best_obj = a;
      for (std::size_t b = 0; b < objects.size(); ++b)
        for (std::size_t j = 0; j < distances.size(); ++j) {
          if (a == b && i == j) continue;
          const double d = (desc[a][i] - desc[b][j]).norm();
          if (d < best) {
            best = d;
            best_obj = b;
          }
        }
      hits += best_obj == a;
      ++total;
    }
  s.nn_same = static_cast<double>(hits) / total;
  s.self /= s.self_n;
  s.other /= s.other_n;
  return s;
}

}  // namespace

TEST(CovarianceScale, SameObjectAtDifferentDistancesIsCloserThanOtherObjects) {
  for (const char* codes : {"PCN", "PCIMIDNKk"}) {
    std::vector<double> self, other;
    const ScaleStats s = runScaleExperiment(codes, &self, &other);
    std::printf(
        "[covariance scale] %s: mean distance to itself %.3f (max %.3f), to others %.3f (min "
        "%.3f), "
        "ratio %.2f; nearest neighbour is the same object for %.0f%%\n",
        codes, s.self, s.max_self, s.other, s.min_other, s.self / s.other, 100.0 * s.nn_same);
    for (std::size_t o = 0; o < self.size(); ++o)
      std::printf("   object %zu: self %.3f other %.3f\n", o, self[o], other[o]);
    EXPECT_LT(s.self, 0.6 * s.other) << codes;
    EXPECT_GE(s.nn_same, 0.9) << codes;
    for (std::size_t o = 0; o < self.size(); ++o)
      EXPECT_LT(self[o], other[o]) << codes << " object " << o;
  }
}

// Experiment (not run by default: --gtest_also_run_disabled_tests): 1-nearest-neighbour
// instance recognition on real frames, train videos 1 and 4, test video 2, every 5th
// frame of apple_1, apple_3, apple_5, ball_1 (the reference's instance protocol, with
// 1-NN on the log-Euclidean distance instead of an SVM), for both unit choices.
TEST(CovarianceScale, DISABLED_RealInstanceNearestNeighbourByUnits) {
  const auto root = kdes::test::sharedData("rgbd-object-sample");
  KDES_REQUIRE_PATH(root);
  kdes::frames::DatasetFilter f;
  f.instances = {"apple_1", "apple_3", "apple_5", "ball_1"};
  f.subsample = 5;
  const auto ds = kdes::frames::Dataset::scan(root.string()).filtered(f);
  std::vector<kdes::frames::RGBDFrame> frames;
  for (std::size_t i = 0; i < ds.size(); ++i) frames.push_back(ds.load(i));
  for (const char* codes : {"PCN", "PNKk", "PCIMIDNKk"})
    for (auto units : {kdes::CovarianceFeatureUnits::Metric, kdes::CovarianceFeatureUnits::Raw}) {
      kdes::CovarianceDescriptorOptions opt;
      opt.features.units = units;
      opt.features.num_threads = 2;
      std::vector<Eigen::VectorXf> d;
      for (const auto& fr : frames) d.push_back(kdes::computeCovarianceDescriptor(fr, codes, opt));
      int hits = 0, tests = 0;
      for (std::size_t i = 0; i < frames.size(); ++i) {
        if (frames[i].id.video != 2) continue;
        double best = 1e300;
        std::size_t arg = 0;
        for (std::size_t j = 0; j < frames.size(); ++j) {
          if (frames[j].id.video == 2) continue;
          const double dist = (d[i] - d[j]).norm();
          if (dist < best) best = dist, arg = j;
        }
        hits += frames[arg].id.instanceName() == frames[i].id.instanceName();
        ++tests;
      }
      std::printf("[covariance 1-NN] %s %s: %d / %d = %.1f%%\n", codes,
                  units == kdes::CovarianceFeatureUnits::Metric ? "metric" : "raw", hits, tests,
                  100.0 * hits / tests);
      EXPECT_GT(tests, 100);
    }
}
