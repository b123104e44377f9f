// kdes_train's memory budget and out-of-core path (eval/memory_budget.h,
// pipeline/store_design_blocks.h, learning/blocked_dual_cd_svm.h) on a synthetic store
// written with FeatureStore::save (3 categories x 2 instances x videos 1, 2, 4, two EMK-named
// blocks): a budget the estimate fits keeps today's path; a small one trains out of core
// with the in-memory accuracy (within one test image per method) and says so (stderr, JSON);
// the same JSON for 1 and 2 threads; too small a budget and a store whose rows do not match
// its frames are exit 2 with the reason, nothing written; a flipped byte is a checksum
// mismatch before training; --memory-limit parsing.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "app_runner.h"
#include "kdes/eval/memory_budget.h"
#include "kdes/eval/option_error.h"
#include "kdes/eval/store_training.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/config.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/store_design_blocks.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using namespace kdes;

namespace {

// Features of 3 x 2 instances, 12 frames per video: an instance's frames share a centre,
// its category's centre plus noise, non-negative as EMK features.
pipeline::FeatureStore syntheticStore() {
  pipeline::FeatureStore s;
  std::mt19937 gen(4);
  std::normal_distribution<float> g(0.f, 1.f);
  const std::vector<std::string> cats{"apple", "ball", "cap"};
  const int dims[2] = {60, 40};
  std::vector<Eigen::VectorXf> centre[2];
  for (int b = 0; b < 2; ++b)
    for (int k = 0; k < 6; ++k) centre[b].push_back(Eigen::VectorXf(dims[b]).unaryExpr([&](float) { return g(gen); }));
  for (int c = 0; c < 3; ++c)
    for (int inst = 1; inst <= 2; ++inst)
      for (int video : {1, 2, 4})
        for (int f = 1; f <= 12; ++f) {
          std::map<std::string, Eigen::VectorXf> feats;
          for (int b = 0; b < 2; ++b) {
            Eigen::VectorXf v(dims[b]);
            for (int r = 0; r < dims[b]; ++r)
              v(r) = std::max(0.f, 1.f + 0.7f * centre[b][static_cast<std::size_t>(c)](r) +
                                       0.5f * centre[b][static_cast<std::size_t>(3 + inst)](r) * (c == 1 ? 1.f : 0.3f) +
                                       1.3f * g(gen)) * 0.01f;
            feats[b == 0 ? "depth-gradient" : "spin"] = v;
          }
          s.add({cats[static_cast<std::size_t>(c)], inst, video, f}, feats);
        }
  s.config = {{"descriptors", "depth-gradient,spin"}, {"config", pipeline::toJson(pipeline::PipelineConfig{})}};
  s.sortFrames();
  return s;
}

class OutOfCore : public ::testing::Test {
 protected:
  void SetUp() override {
    store_dir_ = tmp_.path() / "store";
    fs::create_directories(store_dir_);
    syntheticStore().save((store_dir_ / "features.h5").string());
  }
  eval::StoreTraining open(const std::string& limit, int threads = 2) {
    eval::StoreTrainingOptions o;
    o.features = store_dir_.string();
    o.protocol = "instance-lso";
    o.combine = true;
    o.threads = threads;
    o.memory_limit = limit;
    return eval::openStoreTraining(o);
  }
  // Correct test images per method.
  static std::map<std::string, int> correct(const eval::EvaluationReport& r) {
    std::map<std::string, int> out;
    for (const auto& m : r.results) out[m.name] = m.confusion.counts.trace();
    return out;
  }
  test::TempDir tmp_{"kdes_out_of_core"};
  test::AppRunner run{tmp_.path()};
  fs::path store_dir_;
};

}  // namespace

TEST(MemoryLimit, ParsesSizesAndAuto) {
  EXPECT_EQ(eval::parseMemoryLimit("auto"), 0u);
  EXPECT_EQ(eval::parseMemoryLimit(""), 0u);
  EXPECT_EQ(eval::parseMemoryLimit("512M"), 512ull << 20);
  EXPECT_EQ(eval::parseMemoryLimit("4G"), 4ull << 30);
  EXPECT_EQ(eval::parseMemoryLimit("1.5K"), 1536u);
  EXPECT_EQ(eval::parseMemoryLimit("2000000000"), 2000000000u);
  for (const char* bad : {"0", "-1M", "4X", "M", "12 G", "1e9", "auto2", "4GB"})
    EXPECT_THROW(eval::parseMemoryLimit(bad), eval::OptionError) << bad;
  const std::uint64_t a = eval::autoMemoryBudget();
  EXPECT_GT(a, 0u);
  EXPECT_EQ(eval::formatBytes(512ull << 20), "512 MiB");
  EXPECT_EQ(eval::formatBytes(1288490189ull), "1.2 GiB");
}

TEST_F(OutOfCore, AmpleBudgetKeepsTheInMemoryPath) {
  eval::StoreTraining r = open("1G");
  EXPECT_EQ(r.blocks_from, nullptr);
  EXPECT_EQ(r.training_path.rfind("training in memory (", 0), 0u) << r.training_path;
  EXPECT_EQ(r.store.features.size(), 2u);
  const auto rep = eval::evaluateStore(r);
  EXPECT_FALSE(eval::toJson(rep).contains("training")) << "the in-memory JSON is today's";
}

TEST_F(OutOfCore, SmallBudgetTrainsOutOfCoreWithTheInMemoryAccuracy) {
  eval::StoreTraining mem = open("1G");
  const auto in_memory = correct(eval::evaluateStore(mem));
  eval::StoreTraining ooc = open("40K");
  ASSERT_NE(ooc.blocks_from, nullptr);
  EXPECT_TRUE(ooc.store.features.empty()) << "out of core reads no whole matrix";
  EXPECT_GT(ooc.row_blocks, 3u);
  EXPECT_EQ(ooc.training_path.rfind("training out of core: " + std::to_string(ooc.row_blocks) + " row blocks of ", 0), 0u)
      << ooc.training_path;
  const eval::EvaluationReport rep = eval::evaluateStore(ooc);
  const auto blocked = correct(rep);
  ASSERT_EQ(blocked.size(), 3u);
  for (const auto& [name, c] : in_memory) {
    std::cout << "  " << name << ": in memory " << c << ", out of core " << blocked.at(name) << " of "
              << rep.splits[0].test.size() << "\n";
    EXPECT_LE(std::abs(blocked.at(name) - c), 1) << name;
    EXPECT_GT(c, static_cast<int>(rep.splits[0].test.size()) / 2) << name << ": the problem is learnable";
  }
  const nlohmann::json j = eval::toJson(rep);
  ASSERT_TRUE(j.contains("training"));
  EXPECT_EQ(j["training"]["path"], "out-of-core");
  EXPECT_EQ(j["training"]["block_rows"], ooc.block_rows);
  EXPECT_EQ(j["training"]["memory_budget"], 40 * 1024);
}

TEST_F(OutOfCore, StoreBlocksGiveTheDesignMatrixColumns) {
  const pipeline::FeatureStoreReader reader((store_dir_ / "features.h5").string());
  const pipeline::FeatureStore all = reader.load();
  pipeline::ObjectClassifier clf;
  const std::vector<std::string> descs{"depth-gradient", "spin"};
  clf.prepareDesign(descs);
  const Eigen::MatrixXf D = clf.designMatrix(all.features);
  std::vector<int> rows;
  for (int i = 0; i < static_cast<int>(all.size()); i += 3) rows.push_back(i);
  pipeline::StoreDesignBlocks blocks(reader, clf, rows, 10);
  ASSERT_EQ(blocks.dim(), 100);
  Eigen::MatrixXf B;
  std::size_t k = 0;
  for (std::size_t b = 0; b < blocks.blocks(); ++b) {
    blocks.read(b, B);
    ASSERT_EQ(static_cast<std::size_t>(B.cols()), blocks.start(b + 1) - blocks.start(b));
    for (Eigen::Index c = 0; c < B.cols(); ++c, ++k) EXPECT_EQ(B.col(c), D.col(rows[k])) << "frame " << rows[k];
  }
  EXPECT_EQ(k, rows.size());
  EXPECT_EQ(blocks.storeReads(), 2 * blocks.blocks());
}

TEST_F(OutOfCore, KdesTrainSaysWhichPathAndIsIdenticalForOneAndTwoThreads) {
  KDES_REQUIRE_APP("kdes_train");
  std::string json[2];
  for (int t = 1; t <= 2; ++t) {
    const fs::path j = tmp_.path() / ("t" + std::to_string(t) + ".json");
    const test::RunResult r = run("kdes_train", {store_dir_.string(), "--protocol", "instance-lso", "--combine", "--memory-limit",
                                           "40K", "--threads", std::to_string(t), "--json", j.string()});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("training out of core: "), std::string::npos) << r.output;
    nlohmann::json parsed = nlohmann::json::parse(test::readAll(j));
    EXPECT_EQ(parsed["training"]["path"], "out-of-core");
    parsed.erase("seconds");
    json[t - 1] = parsed.dump();
  }
  EXPECT_EQ(json[0], json[1]) << "1 and 2 threads differ";
  const test::RunResult mem = run("kdes_train", {store_dir_.string(), "--protocol", "instance-lso", "--memory-limit", "1G"});
  ASSERT_EQ(mem.exit_code, 0) << mem.output;
  EXPECT_NE(mem.output.find("training in memory ("), std::string::npos) << mem.output;
}

TEST_F(OutOfCore, TooSmallABudgetIsAClearErrorAndWritesNothing) {
  KDES_REQUIRE_APP("kdes_train");
  const fs::path j = tmp_.path() / "m.json", model = tmp_.path() / "model.h5";
  const test::RunResult r = run("kdes_train", {store_dir_.string(), "--protocol", "instance-lso", "--combine", "--memory-limit",
                                         "2K", "--json", j.string(), "--save-model", model.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("too small for even one row block"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("needs at least "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(j));
  EXPECT_FALSE(fs::exists(model));
  const test::RunResult bad = run("kdes_train", {store_dir_.string(), "--protocol", "instance-lso", "--memory-limit", "4Q"});
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("--memory-limit"), std::string::npos) << bad.output;
  // Methods without a fixed design matrix need the features in memory: said, not attempted.
  const test::RunResult lf = run("kdes_train", {store_dir_.string(), "--protocol", "instance-lso", "--combine", "--memory-limit",
                                          "40K", "--block-weights", "auto", "--json", j.string()});
  EXPECT_EQ(lf.exit_code, 2) << lf.output;
  EXPECT_NE(lf.output.find("out of core trains only linear SVMs on fixed design"), std::string::npos) << lf.output;
  EXPECT_FALSE(fs::exists(j));
}

TEST_F(OutOfCore, AStoreWhoseRowsDoNotMatchItsFramesIsAClearError) {
  KDES_REQUIRE_APP("kdes_train");
  const pipeline::FeatureStore s = syntheticStore();
  io::ModelArchive a;
  s.putMetadata(a);
  const Eigen::MatrixXf& m = s.features.at("spin");
  const std::size_t n = s.size() - 1;  // one row short of the frames
  a.putMatrixRowMajor("features/spin", n, static_cast<std::size_t>(m.rows()),
                      std::vector<float>(m.data(), m.data() + n * static_cast<std::size_t>(m.rows())));
  const fs::path dir = tmp_.path() / "cut";
  fs::create_directories(dir);
  a.save((dir / "features.h5").string());
  const fs::path j = tmp_.path() / "cut.json";
  const test::RunResult r =
      run("kdes_train", {dir.string(), "--protocol", "instance-lso", "--memory-limit", "40K", "--json", j.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "features.h5").string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(j));
}

// Row reads are not checksummed one by one: the out-of-core path verifies each chosen
// descriptor in one streamed pass first, so a flipped byte is the same error as in memory.
TEST_F(OutOfCore, AFlippedByteIsAChecksumMismatchBeforeTraining) {
  const fs::path file = store_dir_ / "features.h5";
  const pipeline::FeatureStore s = pipeline::FeatureStore::load(file.string());
  const Eigen::MatrixXf& m = s.features.at("spin");
  const std::string needle(reinterpret_cast<const char*>(m.data() + 5 * m.rows()), 16);  // frame 5's first values
  std::string bytes = test::readAll(file);
  const auto pos = bytes.find(needle);
  ASSERT_NE(pos, std::string::npos);
  bytes[pos + 2] = static_cast<char>(bytes[pos + 2] ^ 0x04);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  try {
    open("40K");
    ADD_FAILURE() << "no error";
  } catch (const io::ModelFileError& e) {
    EXPECT_EQ(e.kind(), io::ModelFileError::Kind::ChecksumMismatch) << e.what();
    EXPECT_NE(std::string(e.what()).find("features/spin"), std::string::npos) << e.what();
  }
}
