// Issue 17's "wrong or misleading results", through the built apps on data/synthetic
// (small codebooks: seconds per run). Each test failed before its fix.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "app_runner.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/feature_store.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::test::RunResult;

namespace {

bool sameEntry(const kdes::io::ModelArchive& a, const kdes::io::ModelArchive& b, const std::string& name) {
  using K = kdes::io::ModelArchive::EntryKind;
  const K k = a.kind(name);
  if (k != b.kind(name)) return false;
  switch (k) {
    case K::MatrixF32:
    case K::MatrixF64: {
      const auto& x = a.matrixEntry(name, k, -1, -1);
      const auto& y = b.matrixEntry(name, k, -1, -1);
      return x.shape == y.shape && x.f32 == y.f32 && x.f64 == y.f64;
    }
    case K::VectorI32: return a.getInts(name) == b.getInts(name);
    case K::String: return a.getString(name) == b.getString(name);
    case K::Json: return a.getJson(name) == b.getJson(name);
  }
  return false;
}

class CliFrictionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* a : {"kdes_extract", "kdes_info", "kdes_train", "kdes_predict"})
      ASSERT_TRUE(fs::exists(kdes::test::appPath(a))) << "app not built: " << kdes::test::appPath(a);
    src_ = kdes::test::sourceDir() / "data" / "synthetic";
    ASSERT_TRUE(fs::is_directory(src_)) << src_;
    config_ = tmp_.path() / "config.json";
    std::ofstream(config_) << R"({"codebook":{"words":16,"max_frames":12}})";
  }


  std::vector<std::string> extract(const fs::path& data, const fs::path& out, const std::string& descriptors,
                                   std::vector<std::string> more = {}) const {
    std::vector<std::string> a{data.string(), "-o", out.string(), "--descriptors", descriptors,
                               "--config", config_.string(), "--threads", "2", "--batch", "4"};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  }

  static std::set<std::string> instancesOf(const kdes::pipeline::FeatureStore& s) {
    std::set<std::string> out;
    for (const auto& f : s.frames) out.insert(f.instanceName());
    return out;
  }

  kdes::test::TempDir tmp_;
  fs::path src_, config_;
  kdes::test::AppRunner run{tmp_.path()};
};

// Item 1: the store holds exactly what the last command selected; parts of other frames
// stay as a cache; exports of an earlier store do not stay behind.
TEST_F(CliFrictionsTest, StoreHoldsExactlyTheLastSelection) {
  const fs::path out = tmp_.path() / "f";
  RunResult r = run("kdes_extract", extract(src_, out, "size", {"--instance", "box_1,mug_2", "--subsample", "5",
                                                                 "--export", "libsvm"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto both = kdes::pipeline::FeatureStore::load((out / "features.h5").string());
  EXPECT_EQ(instancesOf(both), (std::set<std::string>{"box_1", "mug_2"}));
  const std::size_t n_both = both.size();
  ASSERT_TRUE(fs::exists(out / "size.category.libsvm"));

  r = run("kdes_extract", extract(src_, out, "size", {"--instance", "box_1,mug_2", "--subsample", "3"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(kdes::pipeline::FeatureStore::load((out / "features.h5").string()).size(), n_both);
  EXPECT_FALSE(fs::exists(out / "size.category.libsvm")) << "an export of the earlier store stayed behind";
  EXPECT_FALSE(fs::exists(out / "size.category.libsvm.classes"));

  r = run("kdes_extract", extract(src_, out, "size", {"--instance", "box_1", "--subsample", "5"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("already done"), std::string::npos) << r.output;  // the parts are a cache
  const auto one = kdes::pipeline::FeatureStore::load((out / "features.h5").string());
  EXPECT_EQ(instancesOf(one), std::set<std::string>{"box_1"});
  std::size_t box_1_frames = 0;
  for (const auto& f : both.frames) box_1_frames += f.instanceName() == "box_1";
  EXPECT_EQ(one.size(), box_1_frames);  // exactly the selection: box_1 at --subsample 5

  // A shard run of a new selection that does not complete it leaves no features.h5 of the
  // old selection behind.
  r = run("kdes_extract", extract(src_, out, "size", {"--instance", "cone_1", "--shard", "1/2"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "features.h5")) << r.output;
}

// Item 2: the filter options parse alike in every tool, take one argument each, and an
// empty selection says which filter matched nothing.
TEST_F(CliFrictionsTest, FiltersParseAlikeAndSayWhatMatchedNothing) {
  RunResult r = run("kdes_info", {src_.string(), "--instance", "box_1,mug_2", "--frames", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 instances"), std::string::npos) << r.output;
  r = run("kdes_info", {"--instance", "box_1", src_.string(), "--frames", "0"});  // option before the folder
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 instances"), std::string::npos) << r.output;
  r = run("kdes_info", {"--video", "1", "--category", "box", "--category", "mug", src_.string(), "--frames", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 categories"), std::string::npos) << r.output;

  for (const char* app : {"kdes_info", "kdes_extract"}) {
    std::vector<std::string> a{"--instance", "box_9", src_.string()};
    if (std::string(app) == "kdes_extract") a.insert(a.end(), {"-o", (tmp_.path() / "none").string()});
    r = run(app, a);
    EXPECT_EQ(r.exit_code, 2) << app << ": " << r.output;
    EXPECT_NE(r.output.find("no frame matches --instance box_9"), std::string::npos) << app << ": " << r.output;
    EXPECT_EQ(r.output.find("no frames found"), std::string::npos) << app << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(tmp_.path() / "none" / "features.h5"));
  r = run("kdes_info", {src_.string(), "--category", "box", "--instance", "mug_1"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no frame matches the filters together"), std::string::npos) << r.output;
}

// Items 3 and 4: a colour model on depth-only input is refused up front; every input
// failing is exit 2, not 3; .pcd clouds in the dataset's axes and folders of them work.
TEST_F(CliFrictionsTest, ColourModelsDepthOnlyInputAndPcdClouds) {
  const fs::path out = tmp_.path() / "rgb";
  RunResult r = run("kdes_extract", extract(src_, out, "depth-gradient,rgb-gradient", {"--instance", "box_1,mug_2", "--subsample", "3"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path model = out / "model.h5";
  r = run("kdes_train", {out.string(), "--save-model", model.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // A depth-only copy of box_1 (no _crop.png).
  const fs::path depth_only = tmp_.path() / "depth-only" / "box" / "box_1";
  fs::create_directories(depth_only);
  for (const auto& e : fs::directory_iterator(src_ / "box" / "box_1")) {
    const std::string n = e.path().filename().string();
    if (n.find("_crop.png") == std::string::npos) fs::copy_file(e.path(), depth_only / n);
  }
  r = run("kdes_predict", {"--model", model.string(), (tmp_.path() / "depth-only").string(), "--evaluate"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("_crop.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rgb-gradient"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("parsable name"), std::string::npos) << r.output;
  r = run("kdes_extract", extract(tmp_.path() / "depth-only", tmp_.path() / "rgb-on-depth", "rgb-gradient"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("_crop.png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp_.path() / "rgb-on-depth" / "codebooks.h5"));

  // Every input failing is an input error (2), not a partial failure (3).
  const fs::path broken = tmp_.path() / "broken";
  fs::create_directories(broken);
  for (const char* k : {"crop.png", "maskcrop.png", "loc.txt"})
    fs::copy_file(src_ / "box" / "box_1" / (std::string("box_1_1_1_") + k), broken / (std::string("box_1_1_1_") + k));
  std::ofstream(broken / "box_1_1_1_depthcrop.png") << "not a png";
  r = run("kdes_predict", {"--model", model.string(), broken.string(), "--evaluate"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.find("parsable name"), std::string::npos) << r.output;

  // The dataset's own PCDs (x right, y forward, z up; colour in rgb) with the default
  // --pcd-axes (auto): one file, and a folder of them.
  const fs::path pcd_dir = kdes::test::sharedDir() / "data" / "rgbd-object-pcd-sample";
  ASSERT_TRUE(fs::is_directory(pcd_dir)) << pcd_dir;
  const fs::path ball = pcd_dir / "ball" / "ball_1" / "ball_1_1_1.pcd";
  r = run("kdes_predict", {"--model", model.string(), ball.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ball_1_1_1 "), std::string::npos) << r.output;
  r = run("kdes_predict", {"--model", model.string(), pcd_dir.string(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"ball_1_1_1", "cap_1_1_1", "cell_phone_1_1_1", "cereal_box_1_1_1"})
    EXPECT_NE(r.output.find(std::string("\"frame\":\"") + f + "\""), std::string::npos) << f << ": " << r.output;
  // Read in the wrong convention, the message names the flag that reads it.
  r = run("kdes_predict", {"--model", model.string(), ball.string(), "--pcd-axes", "camera"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--pcd-axes dataset"), std::string::npos) << r.output;
}

// Item 5: codebooks learned for a superset serve a subset (compared per descriptor and
// parameter), and a refusal says what differs.
TEST_F(CliFrictionsTest, CodebooksOfASupersetServeASubset) {
  const fs::path all = tmp_.path() / "all", spin = tmp_.path() / "size-only", reuse = tmp_.path() / "reuse";
  const std::vector<std::string> sel{"--instance", "box_1,mug_2", "--subsample", "3", "--stage", "codebooks"};
  RunResult r = run("kdes_extract", extract(src_, all, "depth-gradient,size", sel));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("kdes_extract", extract(src_, spin, "size", sel));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::string> a = extract(src_, reuse, "size", {"--instance", "box_1,mug_2", "--subsample", "3"});
  a.insert(a.end(), {"--codebooks", all.string()});
  r = run("kdes_extract", a);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The superset's size codebook is the one learned for size alone, value for value.
  const auto A = kdes::io::ModelArchive::load((all / "codebooks.h5").string());
  const auto B = kdes::io::ModelArchive::load((spin / "codebooks.h5").string());
  int compared = 0;
  for (const auto& name : B.names()) {
    if (name.rfind("codebooks/size/", 0) != 0) continue;
    ASSERT_TRUE(A.contains(name)) << name;
    EXPECT_TRUE(sameEntry(A, B, name)) << name;
    ++compared;
  }
  EXPECT_GT(compared, 0);

  // Another size parameter: refused, naming the parameter and both values.
  const fs::path other = tmp_.path() / "other.json";
  std::ofstream(other) << R"({"codebook":{"words":16,"max_frames":12},"size":{"dim":40}})";
  a = {src_.string(), "-o", (tmp_.path() / "refused").string(), "--descriptors", "size", "--config", other.string(),
       "--codebooks", all.string(), "--instance", "box_1"};
  r = run("kdes_extract", a);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/size/dim is 50 in the codebooks, 40 here"), std::string::npos) << r.output;
  // A descriptor the codebooks lack.
  a = extract(src_, tmp_.path() / "refused2", "spin", {"--codebooks", all.string(), "--instance", "box_1"});
  r = run("kdes_extract", a);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("spin: the codebooks were learned for depth-gradient,size only"), std::string::npos) << r.output;
}

// Item 6: the category protocol says which categories it left out, on the terminal and
// in the report.
TEST_F(CliFrictionsTest, CategoryProtocolSaysWhatItLeftOut) {
  const fs::path out = tmp_.path() / "cat";
  RunResult r = run("kdes_extract", extract(src_, out, "size", {"--instance", "box_1,box_2,mug_1,mug_2,cone_1",
                                                                 "--subsample", "5"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("kdes_train", {out.string(), "--protocol", "category", "--trials", "2", "--report", (out / "report").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("left out: 1 of 3 categories"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cone: only one instance (cone_1)"), std::string::npos) << r.output;
  std::ifstream md(out / "report" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  const auto pos = text.find("left out: 1 of 3 categories");
  EXPECT_NE(pos, std::string::npos) << text;
  EXPECT_LT(pos, text.find("| descriptors |")) << "the report says it before the table";
}

}  // namespace
