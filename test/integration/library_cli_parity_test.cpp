// The library calls behind the apps give what the apps give: kdes_extract = extractStore,
// kdes_train = openStoreTraining + evaluateStore / trainStoreModel, kdes_predict =
// predictionInputs + predictInputs (+ predictionAccuracy), kdes_info = frameStatistics.
// Each test runs the built app and the library call on the same input and compares the
// files byte for byte, the metrics JSON field for field (but the wall time), the printed
// lines to the library's values. data/synthetic, small codebooks: seconds per run.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app_runner.h"
#include "kdes/eval/batch_prediction.h"
#include "kdes/eval/frame_selection.h"
#include "kdes/eval/frame_statistics.h"
#include "kdes/eval/store_training.h"
#include "kdes/pipeline/config.h"
#include "kdes/pipeline/store_extraction.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::test::RunResult;

namespace {

using kdes::test::lines;
using kdes::test::readAll;

nlohmann::json withoutSeconds(nlohmann::json j) {
  j.erase("seconds");
  return j;
}

class LibraryCliParityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new kdes::test::TempDir("kdes_parity");
    runner_ = new kdes::test::AppRunner{tmp_->path()};
    config_ = tmp_->path() / "config.json";
    std::ofstream(config_) << R"({"codebook":{"words":16,"max_frames":12}})";
  }
  static void TearDownTestSuite() {
    delete runner_;
    delete tmp_;
  }
  void SetUp() override {
    for (const char* a : {"kdes_extract", "kdes_train", "kdes_predict", "kdes_info"})
      KDES_REQUIRE_APP(a);
    KDES_REQUIRE_PATH(data());
  }
  static fs::path data() { return kdes::test::sourceDir() / "data" / "synthetic"; }
  static const std::vector<std::string>& instances() {
    static const std::vector<std::string> v{"box_1", "box_2", "mug_1", "mug_2"};
    return v;
  }
  static RunResult run(const std::string& app, const std::vector<std::string>& args) {
    return (*runner_)(app, args);
  }

  /// The store of kdes_extract (once per suite): depth-gradient and size of 4 instances.
  static fs::path cliStore() {
    static fs::path out;
    if (out.empty()) {
      out = tmp_->path() / "cli";
      const RunResult r =
          run("kdes_extract",
              {data().string(), "-o", out.string(), "--descriptors", "depth-gradient,size",
               "--config", config_.string(), "--instance", "box_1,box_2,mug_1,mug_2", "--subsample",
               "5", "--batch", "4", "--threads", "2"});
      EXPECT_EQ(r.exit_code, 0) << r.output;
    }
    return out;
  }

  static kdes::test::TempDir* tmp_;
  static kdes::test::AppRunner* runner_;
  static fs::path config_;
};
kdes::test::TempDir* LibraryCliParityTest::tmp_ = nullptr;
kdes::test::AppRunner* LibraryCliParityTest::runner_ = nullptr;
fs::path LibraryCliParityTest::config_;

TEST_F(LibraryCliParityTest, ExtractStoreWritesTheFilesOfKdesExtract) {
  const fs::path cli = cliStore();
  ASSERT_FALSE(HasFailure());
  kdes::frames::DatasetFilter filter;
  filter.instances = instances();
  filter.subsample = 5;
  const kdes::frames::Dataset ds = kdes::eval::selectFrames(data().string(), filter);
  kdes::pipeline::StoreExtractionOptions o;
  o.features.output_dir = (tmp_->path() / "lib").string();
  o.features.threads = 2;
  o.features.batch_size = 4;
  const auto types = kdes::pipeline::parseDescriptorList("depth-gradient,size");
  const auto result =
      kdes::pipeline::extractStore(ds, kdes::pipeline::loadConfigFile(config_.string()), types, o);
  ASSERT_TRUE(result.features_run && result.summary.merged);
  EXPECT_EQ(result.summary.computed, static_cast<int>(ds.size()));
  for (const char* f : {"features.h5", "codebooks.h5"}) {
    ASSERT_TRUE(fs::exists(cli / f) && fs::exists(tmp_->path() / "lib" / f)) << f;
    EXPECT_TRUE(readAll(cli / f) == readAll(tmp_->path() / "lib" / f))
        << f << " differs from kdes_extract's";
  }
}

TEST_F(LibraryCliParityTest, EvaluateStoreGivesTheMetricsOfKdesTrain) {
  const fs::path store = cliStore();
  ASSERT_FALSE(HasFailure());
  const fs::path json = tmp_->path() / "cli-metrics.json";
  const RunResult r =
      run("kdes_train", {store.string(), "--protocol", "category", "--trials", "2", "--combine",
                         "--block-weights", "auto", "--seed", "3", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;

  kdes::eval::StoreTrainingOptions o;
  o.features = store.string();
  o.protocol = "category";
  o.trials = 2;
  o.combine = true;
  o.block_weights = "auto";
  o.seed = 3;
  kdes::eval::StoreTraining training = kdes::eval::openStoreTraining(o);
  EXPECT_TRUE(training.model_path.empty());  // a protocol without --save-model trains no model
  const kdes::eval::EvaluationReport rep = kdes::eval::evaluateStore(training);
  const auto cli = nlohmann::json::parse(readAll(json));
  EXPECT_EQ(withoutSeconds(kdes::eval::toJson(rep)), withoutSeconds(cli));
  EXPECT_NE(r.output.find(kdes::eval::summaryTable(rep)), std::string::npos) << r.output;
  // The file the library writes is the CLI's, but for the wall time.
  const fs::path lib_json = tmp_->path() / "lib-metrics.json";
  kdes::eval::writeMetricsJson(rep, lib_json.string());
  const auto a = lines(readAll(json)), b = lines(readAll(lib_json));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].find("\"seconds\":") == std::string::npos) {
      EXPECT_EQ(a[i], b[i]) << "line " << i + 1;
    }
  }
}

TEST_F(LibraryCliParityTest, TrainStoreModelSavesTheModelOfKdesTrainAndPredictsAsKdesPredict) {
  const fs::path store = cliStore();
  ASSERT_FALSE(HasFailure());
  const fs::path cli_model = tmp_->path() / "cli-model.h5",
                 lib_model = tmp_->path() / "lib-model.h5";
  RunResult r = run("kdes_train", {store.string(), "--seed", "5", "--block-weights", "size=2",
                                   "--save-model", cli_model.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  kdes::eval::StoreTrainingOptions o;
  o.features = (store / "features.h5").string();  // the file itself, as kdes_train accepts
  o.seed = 5;
  o.block_weights = "size=2";
  o.model_path = lib_model.string();
  std::vector<std::string> notices;
  o.notice = [&](const std::string& m) { notices.push_back(m); };
  kdes::eval::StoreTraining training = kdes::eval::openStoreTraining(o);
  const kdes::eval::TrainedModel m = kdes::eval::trainStoreModel(training);
  EXPECT_EQ(m.label, "category");
  EXPECT_EQ(m.path, lib_model.string());
  ASSERT_TRUE(fs::exists(cli_model) && fs::exists(lib_model));
  EXPECT_TRUE(readAll(cli_model) == readAll(lib_model))
      << "the library's model file differs from kdes_train's";
  for (const auto& n : notices)
    EXPECT_NE(r.output.find("kdes_train: " + n), std::string::npos) << n << "\n" << r.output;
  EXPECT_FALSE(notices.empty());

  // kdes_predict --json --evaluate on a folder = the library's outcomes and accuracy.
  r = run("kdes_predict", {"--model", cli_model.string(), data().string(), "--instance",
                           "box_1,mug_1,cone_1", "--subsample", "7", "--json", "--evaluate"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rec = kdes::pipeline::Recognizer::load(lib_model.string());
  kdes::eval::PredictionInputOptions po;
  po.filter.instances = {"box_1", "mug_1", "cone_1"};
  po.filter.subsample = 7;
  const auto outcomes =
      kdes::eval::predictInputs(rec, kdes::eval::predictionInputs({data().string()}, rec, po));
  std::vector<std::string> json_lines;
  for (const auto& l : lines(r.output))
    if (!l.empty() && l[0] == '{') json_lines.push_back(l);
  ASSERT_EQ(json_lines.size(), outcomes.size()) << r.output;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    EXPECT_EQ(json_lines[i], kdes::eval::predictionJson(outcomes[i]).dump());
  const std::string acc =
      kdes::eval::accuracySummary(kdes::eval::predictionAccuracy(rec, outcomes));
  EXPECT_NE(r.output.find(acc), std::string::npos) << acc << "\n" << r.output;
  EXPECT_NE(acc.find("a class the model does not know"), std::string::npos) << acc;  // cone
}

TEST_F(LibraryCliParityTest, FrameStatisticsAreWhatKdesInfoPrints) {
  const RunResult r = run("kdes_info", {data().string(), "--instance", "mug_2", "--frames", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  kdes::frames::DatasetFilter filter;
  filter.instances = {"mug_2"};
  const kdes::frames::Dataset ds = kdes::eval::selectFrames(data().string(), filter);
  ASSERT_GT(ds.size(), 0u);
  const kdes::geometry::Intrinsics K;
  std::vector<double> valid;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto s = kdes::eval::frameStatistics(ds.load(i), K, true);
    valid.push_back(s.valid_depth);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.3f", s.extent.x(), s.extent.y(), s.extent.z());
    const std::string row = ds.entries()[i].id.name();
    const auto pos = r.output.find(row + " ");
    ASSERT_NE(pos, std::string::npos) << row;
    const std::string line = r.output.substr(pos, r.output.find('\n', pos) - pos);
    EXPECT_NE(line.find(std::to_string(s.width) + "x" + std::to_string(s.height)),
              std::string::npos)
        << line;
    EXPECT_NE(line.find(buf), std::string::npos) << line;
  }
  const auto v = kdes::eval::spreadOf(valid);
  std::ostringstream want;
  want << std::fixed << std::setprecision(3) << "valid-depth fraction over " << valid.size()
       << " frames: min " << v.min << ", median " << v.median << ", max " << v.max << "\n";
  EXPECT_NE(r.output.find(want.str()), std::string::npos) << want.str() << r.output;
}

}  // namespace
