// End to end on the real RGB-D Object Dataset sample (skipped when ../shared/data is
// absent): instance recognition (instance-lso: train videos 1 and 4, test video 2) on
// apple_1, apple_3, apple_5 and ball_1, through the library API exactly as kdes_extract
// and kdes_train run it, reduced to fit the CI budget: every 10th frame (270 frames,
// 89 test images), the depth descriptors, 200 words, codebooks from every frame.
//
// Thresholds: see the constants below and docs/results.md (full protocol figures).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>

#include "kdes/eval/evaluation.h"
#include "kdes/eval/store_training.h"
#include "kdes/frames/dataset.h"
#include "kdes/pipeline/config.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/store_extraction.h"
#include "kdes/pipeline/extractor.h"
#include "kdes/pipeline/feature_store.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using namespace kdes;

namespace {

const char* kDepth = "depth-gradient,depth-lbp,size,spin";

// Accuracy floors (%), 89 test images (one image = 1.12 points). Measured on this reduced
// run (codebook seed 1, docs/results.md): depth-gradient 67.4, depth-lbp 60.7, size 53.9,
// spin 77.5, joint depth 78.7 (l2 blocks) / 77.5 (none). The floors sit about 8 images
// (4 sd of the reference's seed spread of about 2 points) below, and the joint floor stays
// above the reference package's full-protocol joint depth figure (70.8 %); size is the
// figure of a classifier that separates apple_1 and ball_1 only (53.9 %) minus 4 images.
constexpr double kMinGradient = 58, kMinLBP = 52, kMinSize = 49, kMinSpin = 68, kMinJoint = 71;
// l2 block normalisation (the default) must not cost more than 3 test images against the
// plain concatenation (full protocol: within 0.6 points either way).
constexpr double kMaxL2Loss = 3.4;
// Automatic block weights must not cost more than 2 test images against equal blocks.
constexpr double kMaxAutoLoss = 2.3;

// Extracts the reduced sample once for all tests of this file.
class RealSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path root = test::sharedData("rgbd-object-sample");
    if (!fs::exists(root)) return;
    frames::DatasetFilter filter;
    filter.instances = {"apple_1", "apple_3", "apple_5", "ball_1"};
    filter.subsample = 10;
    const frames::Dataset ds = frames::Dataset::scan(root.string()).filtered(filter);

    pipeline::PipelineConfig config;
    config.codebook.words = 200;
    config.codebook.max_frames = 0;  // every frame of the run, as the reference package
    const auto types = pipeline::parseDescriptorList(kDepth);
    pipeline::LocalExtractor local(config, types);
    pipeline::CodebookOptions co;
    co.threads = 2;
    co.log = [](const std::string&) {};
    pipeline::FeatureExtractor fx(config, types, pipeline::learnCodebooks(ds, local, co));

    tmp_ = new test::TempDir("kdes_real_sample");
    pipeline::ExtractionOptions eo;
    eo.output_dir = (tmp_->path() / "features").string();
    eo.threads = 2;
    eo.config = {{"descriptors", kDepth}, {"config", pipeline::toJson(config)}};
    eo.log = [](const std::string&) {};
    const auto sum = pipeline::runExtraction(ds, [&](const frames::RGBDFrame& f) { return fx(f); }, eo);
    frames_ = static_cast<int>(ds.size());
    failed_ = sum.failed_total;
    store_path_ = sum.store_path;
    store_ = new pipeline::FeatureStore(pipeline::FeatureStore::load(sum.store_path));
  }
  static void TearDownTestSuite() {
    delete store_;
    delete tmp_;
    store_ = nullptr;
    tmp_ = nullptr;
  }
  void SetUp() override {
    KDES_REQUIRE_PATH(test::sharedData("rgbd-object-sample"));
    ASSERT_NE(store_, nullptr);
  }

  // Accuracy (%) by method name ("depth-gradient", ..., "combined(...)").
  static std::map<std::string, double> evaluate(const std::string& block_normalization, bool auto_weights = false,
                                                std::map<std::string, double>* weights = nullptr) {
    eval::EvaluationOptions eo;
    eo.classifier.auto_block_weights = auto_weights;
    eo.protocol = "instance-lso";
    eo.descriptors = {"depth-gradient", "depth-lbp", "size", "spin"};
    eo.combine = true;
    eo.classifier.block_normalization = block_normalization;
    eo.classifier.combination = "concatenation";  // the reference's joint row
    eo.classifier.threads = 2;
    eo.log = [](const std::string&) {};
    const eval::EvaluationReport rep = eval::evaluate(*store_, eo);
    std::map<std::string, double> acc;
    for (const auto& r : rep.results) {
      acc[r.descriptors.size() > 1 ? "joint" : r.name] = 100.0 * r.summary.mean;
      if (weights && r.descriptors.size() > 1 && !r.block_weights.empty()) *weights = r.block_weights.front();
    }
    return acc;
  }

  static test::TempDir* tmp_;
  static pipeline::FeatureStore* store_;
  static std::string store_path_;
  static int frames_, failed_;
};
test::TempDir* RealSample::tmp_ = nullptr;
pipeline::FeatureStore* RealSample::store_ = nullptr;
std::string RealSample::store_path_;
int RealSample::frames_ = 0;
int RealSample::failed_ = 0;

}  // namespace

TEST_F(RealSample, EveryFrameIsDescribed) {
  EXPECT_EQ(frames_, 270);  // 4 instances x 3 videos, every 10th frame (1, 11, 21, ...)
  EXPECT_EQ(failed_, 0);
  EXPECT_EQ(static_cast<int>(store_->size()), frames_);
  for (const char* d : {"depth-gradient", "depth-lbp", "size", "spin"}) {
    ASSERT_TRUE(store_->features.count(d)) << d;
    EXPECT_EQ(store_->features.at(d).rows(), 14 * 200) << d;  // 1 + 4 + 9 cells x 200 words
    EXPECT_TRUE(store_->features.at(d).allFinite()) << d;
  }
}

TEST_F(RealSample, DepthDescriptorsMatchOrBeatTheReference) {
  const auto acc = evaluate("l2");
  for (const auto& [name, a] : acc) std::cout << "  " << name << ": " << a << " %\n";
  EXPECT_GE(acc.at("depth-gradient"), kMinGradient);
  EXPECT_GE(acc.at("depth-lbp"), kMinLBP);
  EXPECT_GE(acc.at("size"), kMinSize);
  EXPECT_GE(acc.at("spin"), kMinSpin);
  EXPECT_GE(acc.at("joint"), kMinJoint);
}

// The in-place linear SVM (the default: liblinear's path on the float matrix) predicts what
// liblinear itself predicts: every method's correct test images within one (issue 14), and
// the per-class seeded, parallel variant within its stopping tolerance (two images).
TEST_F(RealSample, InPlaceLinearSVMPredictsAsLiblinear) {
  auto correct = [](learning::LinearImplementation impl) {
    eval::EvaluationOptions eo;
    eo.protocol = "instance-lso";
    eo.descriptors = {"depth-gradient", "depth-lbp", "size", "spin"};
    eo.combine = true;
    eo.classifier.threads = 2;
    eo.classifier.linear.implementation = impl;
    eo.log = [](const std::string&) {};
    const eval::EvaluationReport rep = eval::evaluate(*store_, eo);
    std::map<std::string, Eigen::MatrixXi> out;
    for (const auto& r : rep.results) out[r.name] = r.confusion.counts;
    return out;
  };
  const auto lib = correct(learning::LinearImplementation::Liblinear);
  const auto ours = correct(learning::LinearImplementation::InPlace);
  const auto par = correct(learning::LinearImplementation::InPlaceParallel);
  ASSERT_EQ(lib.size(), 5u);
  for (const auto& [name, c] : lib) {
    const int ok = c.trace(), o = ours.at(name).trace(), p = par.at(name).trace();
    std::cout << "  " << name << ": liblinear " << ok << ", in-place " << o << ", in-place-parallel " << p
              << " correct of " << c.sum() << "\n";
    EXPECT_LE(std::abs(o - ok), 1) << name;
    EXPECT_LE((ours.at(name) - c).cwiseAbs().sum(), 2) << name << ": more than one test image moved";
    EXPECT_LE(std::abs(p - ok), 2) << name;
  }
}

TEST_F(RealSample, L2BlockNormalizationCostsNothingOnJointDepth) {
  const double l2 = evaluate("l2").at("joint");
  const double none = evaluate("none").at("joint");
  std::cout << "  joint depth: l2 " << l2 << " %, none " << none << " %\n";
  EXPECT_GE(l2, none - kMaxL2Loss);
}

// --block-weights auto (chosen on videos 1 <-> 4 only): spin, the strongest depth block,
// gets the largest weight, and the joint row is not worse than equal blocks by more than
// 2 test images (full protocol: +2.6 points over 3 codebook seeds, docs/results.md).
TEST_F(RealSample, AutoBlockWeightsFavourSpin) {
  std::map<std::string, double> w;
  const double equal = evaluate("l2").at("joint");
  const double weighted = evaluate("l2", true, &w).at("joint");
  std::cout << "  joint depth: equal blocks " << equal << " %, auto weights " << weighted << " % ("
            << pipeline::formatBlockWeights(w) << ")\n";
  ASSERT_EQ(w.size(), 4u);
  for (const char* d : {"depth-gradient", "depth-lbp", "size"}) EXPECT_GE(w.at("spin"), w.at(d)) << d;
  EXPECT_GT(w.at("spin"), std::min({w.at("depth-gradient"), w.at("depth-lbp"), w.at("size")}));
  EXPECT_GE(weighted, equal - kMaxAutoLoss);
  EXPECT_GE(weighted, kMinJoint);
}

// kdes_train's out-of-core path (--memory-limit below the in-memory estimate: the store
// read in row blocks, eval/memory_budget.h) reaches the in-memory answer: every method's
// correct test images within one of the in-memory path's (issue 14), and it says so.
TEST_F(RealSample, OutOfCoreTrainingMatchesTheInMemoryPath) {
  auto run = [&](const std::string& limit, std::string& path) {
    eval::StoreTrainingOptions o;
    o.features = store_path_;
    o.protocol = "instance-lso";
    o.descriptors = "depth-gradient,spin";  // two blocks and their combination (CI time)
    o.combine = true;
    o.threads = 2;
    o.memory_limit = limit;
    eval::StoreTraining st = eval::openStoreTraining(o);
    path = st.training_path;
    std::map<std::string, int> out;
    for (const auto& r : eval::evaluateStore(st).results) out[r.name] = r.confusion.counts.trace();
    return out;
  };
  std::string mem_path, ooc_path;
  const auto mem = run("4G", mem_path);
  const auto ooc = run("3M", ooc_path);  // 6 MiB of features: about 50 frames per block
  EXPECT_EQ(mem_path.rfind("training in memory (", 0), 0u) << mem_path;
  EXPECT_EQ(ooc_path.rfind("training out of core: ", 0), 0u) << ooc_path;
  std::cout << "  " << ooc_path << "\n";
  ASSERT_EQ(mem.size(), 3u);
  for (const auto& [name, c] : mem) {
    std::cout << "  " << name << ": in memory " << c << ", out of core " << ooc.at(name) << " correct\n";
    EXPECT_LE(std::abs(ooc.at(name) - c), 1) << name;
  }
}
