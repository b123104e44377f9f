// kdes_extract -> kdes_train -> kdes_predict on data/synthetic: accuracy above stated
// thresholds, identical stores for any thread count and for sharded runs merged, and
// the CLIs' bad-input paths. The tools are run as a user runs them.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "kdes/eval/training.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/recognizer.h"
#include "test_utils.h"

namespace fs = std::filesystem;

namespace {

std::string bin(const std::string& app) { return std::string(KDES_BINARY_DIR) + "/apps/" + app; }
std::string data() { return (kdes::test::sourceDir() / "data/synthetic").string(); }

struct CmdResult {
  int code;
  std::string out, err;
};

// Runs a shell command; returns the exit code and what it printed.
CmdResult run(const std::string& cmd, const fs::path& tmp) {
  const fs::path o = tmp / "stdout.txt", e = tmp / "stderr.txt";
  const int rc = std::system((cmd + " >" + o.string() + " 2>" + e.string()).c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(o), slurp(e)};
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

double accuracyOf(const nlohmann::json& metrics, const std::string& name) {
  for (const auto& r : metrics.at("results"))
    if (r.at("name") == name) return r.at("mean").get<double>();
  ADD_FAILURE() << "no result " << name << " in " << metrics.dump().substr(0, 400);
  return -1;
}

void expectSameStore(const fs::path& a, const fs::path& b) {
  const auto x = kdes::pipeline::FeatureStore::load(a.string()), y = kdes::pipeline::FeatureStore::load(b.string());
  ASSERT_EQ(x.frames.size(), y.frames.size());
  for (std::size_t i = 0; i < x.frames.size(); ++i) EXPECT_EQ(x.frames[i], y.frames[i]);
  ASSERT_EQ(x.features.size(), y.features.size());
  for (const auto& [name, m] : x.features) {
    ASSERT_EQ(m.rows(), y.features.at(name).rows()) << name;
    EXPECT_TRUE((m.array() == y.features.at(name).array()).all()) << name << " differs";
  }
}

class AppsEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(bin("kdes_extract"))) return;
    tmp_ = new kdes::test::TempDir("kdes_e2e");
    std::ofstream(tmp_->path() / "cfg.json") << R"({"codebook": {"words": 100, "max_frames": 120}})";
    // Depth descriptors and covariance: shapes are separable by size and shape.
    extract_ = run(bin("kdes_extract") + " " + data() + " -o " + (tmp_->path() / "f").string() +
                       " --descriptors depth,covariance --threads 2 --config " + (tmp_->path() / "cfg.json").string(),
                   tmp_->path());
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  void SetUp() override {
    KDES_REQUIRE(fs::exists(bin("kdes_extract")), "apps not built: " << bin("kdes_extract"));
  }
  static kdes::test::TempDir* tmp_;
  static CmdResult extract_;
};
kdes::test::TempDir* AppsEndToEnd::tmp_ = nullptr;
CmdResult AppsEndToEnd::extract_;

}  // namespace

TEST_F(AppsEndToEnd, ExtractsEveryFrame) {
  ASSERT_EQ(extract_.code, 0) << extract_.err;
  const auto s = kdes::pipeline::FeatureStore::load((tmp_->path() / "f/features.h5").string());
  EXPECT_EQ(s.size(), 270u);
  EXPECT_EQ(s.features.size(), 6u);
  EXPECT_EQ(s.features.at("depth-gradient").rows(), 14 * 100);
  EXPECT_EQ(s.features.at("covariance").rows(), 253);
  EXPECT_TRUE(s.failed_frames.empty());
}

TEST_F(AppsEndToEnd, InstanceAndCategoryAccuracyAboveThresholds) {
  ASSERT_EQ(extract_.code, 0) << extract_.err;
  const fs::path f = tmp_->path() / "f";
  const auto inst = run(bin("kdes_train") + " " + f.string() + " --protocol instance-lso --combine --descriptors depth --json " +
                            (tmp_->path() / "inst.json").string() + " --report " + (tmp_->path() / "rep").string(),
                        tmp_->path());
  ASSERT_EQ(inst.code, 0) << inst.err;
  const auto mi = readJson(tmp_->path() / "inst.json");
  // Thresholds: measured 95.6 % combined and 85.6 % spin alone on this data (docs/pipeline.md).
  EXPECT_GE(accuracyOf(mi, "combined(depth-gradient+depth-lbp+size+kpca+spin)"), 0.85);
  EXPECT_GE(accuracyOf(mi, "spin"), 0.70);
  EXPECT_TRUE(fs::exists(tmp_->path() / "rep/report.md"));
  EXPECT_TRUE(fs::exists(tmp_->path() / "rep/confusion_spin.png"));
  EXPECT_NE(inst.out.find("combined(depth-gradient+depth-lbp+size+kpca+spin)"), std::string::npos);

  const auto cat = run(bin("kdes_train") + " " + f.string() + " --protocol category --trials 3 --combine --json " +
                           (tmp_->path() / "cat.json").string(),
                       tmp_->path());
  ASSERT_EQ(cat.code, 0) << cat.err;
  const auto mc = readJson(tmp_->path() / "cat.json");
  // Measured 98.1 +- 2.3 % (depth combined), 94 % depth-gradient, 82 % covariance (chance 17 %).
  EXPECT_GE(accuracyOf(mc, "depth-gradient"), 0.80);
  EXPECT_GE(accuracyOf(mc, "covariance"), 0.60);
  EXPECT_EQ(mc.at("splits").size(), 3u);
  EXPECT_EQ(mc.at("results").back().at("accuracy").size(), 3u);
}

TEST_F(AppsEndToEnd, SavedModelPredictsAndEvaluatesAnotherFolder) {
  ASSERT_EQ(extract_.code, 0) << extract_.err;
  const fs::path f = tmp_->path() / "f", model = tmp_->path() / "model.h5";
  // Train on videos 1 and 4 only (a filtered copy of the store is not needed: train on
  // everything, then check the CLI on held-out data generated with another seed).
  const auto tr = run(bin("kdes_train") + " " + f.string() + " --label category --descriptors depth-gradient,spin --save-model " +
                          model.string(),
                      tmp_->path());
  ASSERT_EQ(tr.code, 0) << tr.err;
  ASSERT_TRUE(fs::exists(model));
  {  // The library call the CLI makes gives the same recogniser (order of names given does not matter).
    auto store = kdes::pipeline::FeatureStore::load((f / "features.h5").string(), {"spin", "depth-gradient"});
    const auto features = store.features;
    kdes::eval::TrainOptions to;
    to.descriptors = {"spin", "depth-gradient"};
    const auto lib = kdes::eval::trainRecognizer(store, (f / "codebooks.h5").string(), to);
    EXPECT_TRUE(store.features.empty()) << "the chosen matrices are moved out of the store";
    const auto cli = kdes::pipeline::Recognizer::load(model.string());
    EXPECT_EQ(lib.training().at("descriptors"), cli.training().at("descriptors"));
    EXPECT_EQ(lib.classifier().classes(), cli.classifier().classes());
    const auto a = lib.predictFeatures(features), b = cli.predictFeatures(features);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].label, b[i].label);
      EXPECT_EQ(a[i].scores, b[i].scores);
    }
    auto empty = kdes::pipeline::FeatureStore::load((f / "features.h5").string(), {"spin"});
    to.descriptors = {"size"};
    EXPECT_THROW(kdes::eval::trainRecognizer(empty, (f / "codebooks.h5").string(), to), std::invalid_argument);
  }
  const fs::path other = tmp_->path() / "other";
  ASSERT_EQ(run(bin("kdes_synth") + " " + other.string() + " --seed 77 --frames-per-revolution 2 --categories sphere box torus",
                tmp_->path()).code, 0);
  const auto pr = run(bin("kdes_predict") + " --model " + model.string() + " " + other.string() + " --evaluate", tmp_->path());
  ASSERT_EQ(pr.code, 0) << pr.err;
  EXPECT_NE(pr.out.find("accuracy (category)"), std::string::npos) << pr.out;
  // Other noise and instances of the same generator: most frames right.
  const auto pos = pr.out.find("accuracy (category): ");
  ASSERT_NE(pos, std::string::npos);
  EXPECT_GE(std::stod(pr.out.substr(pos + 21)), 60.0) << pr.out;
  const auto js = run(bin("kdes_predict") + " --model " + model.string() + " --json " + other.string() +
                          "/sphere/sphere_1/sphere_1_1_1_depthcrop.png",
                      tmp_->path());
  ASSERT_EQ(js.code, 0) << js.err;
  const auto line = nlohmann::json::parse(js.out.substr(0, js.out.find('\n')));
  EXPECT_EQ(line.at("frame"), "sphere_1_1_1");
  EXPECT_EQ(line.at("scores").size(), 6u);
  // A model that does not match the requested descriptors is refused.
  const auto mismatch = run(bin("kdes_predict") + " --model " + model.string() + " --descriptors size " + other.string(), tmp_->path());
  EXPECT_EQ(mismatch.code, 2);
  EXPECT_NE(mismatch.err.find("depth-gradient,spin"), std::string::npos) << mismatch.err;
}

TEST_F(AppsEndToEnd, IdenticalStoresForAnyThreadCountAndForShards) {
  const fs::path t = tmp_->path();
  const std::string common = " --descriptors depth-gradient,spin,covariance --instance box_1,sphere_2,torus_3 --config " +
                             (t / "cfg.json").string();
  ASSERT_EQ(run(bin("kdes_extract") + " " + data() + " -o " + (t / "t1").string() + common + " --threads 1", t).code, 0);
  ASSERT_EQ(run(bin("kdes_extract") + " " + data() + " -o " + (t / "t2").string() + common + " --threads 2 --batch 7", t).code, 0);
  expectSameStore(t / "t1/features.h5", t / "t2/features.h5");
  // Two shards into one folder; the second run completes the set and merges.
  const auto s2 = run(bin("kdes_extract") + " " + data() + " -o " + (t / "sh").string() + common + " --shard 2/2", t);
  ASSERT_EQ(s2.code, 0) << s2.err;
  EXPECT_FALSE(fs::exists(t / "sh/features.h5"));
  ASSERT_EQ(run(bin("kdes_extract") + " " + data() + " -o " + (t / "sh").string() + common + " --shard 1/2", t).code, 0);
  expectSameStore(t / "t1/features.h5", t / "sh/features.h5");
  // Training is deterministic too: the same metrics twice.
  for (int k = 0; k < 2; ++k)
    ASSERT_EQ(run(bin("kdes_train") + " " + (t / "t1").string() + " --protocol instance-lso --combine --json " +
                      (t / ("m" + std::to_string(k) + ".json")).string(), t).code, 0);
  auto a = readJson(t / "m0.json"), b = readJson(t / "m1.json");
  a.erase("seconds");
  b.erase("seconds");
  EXPECT_EQ(a, b);
}

TEST_F(AppsEndToEnd, BadInputsGiveDocumentedExitCodesAndMessages) {
  const fs::path t = tmp_->path();
  auto r = run(bin("kdes_extract") + " " + data() + " -o " + (t / "x").string() + " --descriptors depth,normals", t);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("unknown descriptor \"normals\""), std::string::npos) << r.err;
  r = run(bin("kdes_extract") + " /nonexistent/kdes -o " + (t / "x").string(), t);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/kdes"), std::string::npos) << r.err;
  fs::create_directories(t / "empty");
  r = run(bin("kdes_extract") + " " + (t / "empty").string() + " -o " + (t / "x").string(), t);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no frames"), std::string::npos) << r.err;
  std::ofstream(t / "afile") << "x";
  r = run(bin("kdes_extract") + " " + data() + " --instance box_1 -o " + (t / "afile/out").string(), t);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("afile/out"), std::string::npos) << r.err;
  r = run(bin("kdes_train") + " " + (t / "empty").string(), t);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("features.h5"), std::string::npos) << r.err;
  r = run(bin("kdes_predict") + " --model " + (t / "afile").string() + " " + data(), t);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("afile"), std::string::npos) << r.err;
  r = run(bin("kdes_train") + " --no-such-flag", t);
  EXPECT_EQ(r.code, 1);
  r = run(bin("kdes_extract") + " --help", t);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("Examples"), std::string::npos);
  r = run(bin("kdes_predict") + " --version", t);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("kdes "), std::string::npos);
}

TEST(AppsDepthOnly, CovarianceOnFramesWithoutColourUsesTheDepthOnlySetAndTheModelRecordsIt) {
  // Real masked depth crops without _crop.png or _maskcrop.png: `covariance` asked for
  // with the default (colour) set gives the depth-only set PDNKk, says so, and the store
  // and the saved model record the set used.
  const fs::path d = kdes::test::sharedData("rgbd-object-depthonly-sample");
  ASSERT_TRUE(fs::exists(d)) << d << " is missing";
  ASSERT_TRUE(fs::exists(bin("kdes_extract"))) << "apps not built";
  kdes::test::TempDir t("kdes_e2e_depthonly");
  const fs::path f = t.path() / "f", model = t.path() / "m.h5";
  const auto ex = run(bin("kdes_extract") + " " + d.string() + " -o " + f.string() +
                          " --descriptors covariance --instance apple_1,apple_3,ball_1,ball_3 --threads 2",
                      t.path());
  ASSERT_EQ(ex.code, 0) << ex.err;
  EXPECT_NE(ex.err.find("depth-only feature set PDNKk"), std::string::npos) << ex.err;
  const auto s = kdes::pipeline::FeatureStore::load((f / "features.h5").string());
  EXPECT_EQ(s.size(), 8u);
  EXPECT_TRUE(s.failed_frames.empty());
  EXPECT_EQ(s.config.at("config").at("covariance").at("features"), "PDNKk");
  EXPECT_EQ(s.features.at("covariance").rows(), 78);  // 12 features (P 3, D 3, N 3, K 1, k 2): 12 * 13 / 2
  const auto tr = run(bin("kdes_train") + " " + f.string() + " --label category --save-model " + model.string(), t.path());
  ASSERT_EQ(tr.code, 0) << tr.err;
  const auto rec = kdes::pipeline::Recognizer::load(model.string());
  EXPECT_EQ(rec.config().covariance.features, "PDNKk");
}
