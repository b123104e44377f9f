// Determinism (issue 8): the feature store, the codebooks, a trained model and the
// evaluation reports (metrics JSON, Markdown, PNG plots) are bit-identical across thread
// counts (1 vs 2) and across two runs with the same seeds, through the built apps.
//
// Files are compared byte for byte (ModelArchive writes no timestamps, so equal content
// means equal bytes). The only exclusion: JSON keys named "seconds" (the evaluation's
// wall time, the one timing field of the metrics JSON); every other line of the JSON must
// be identical. The comparison can fail: other seeds must give other codebooks and splits.
// Every run works in the same folder (then moved aside): the model file records the
// absolute path of its training features as provenance.
//
// Subset: data/synthetic, categories box and mug (6 instances), every 2nd frame (54
// frames), descriptors depth-gradient, kpca, size, color (seeded k-means, kpca's seeded
// basis sample), 20 words; kdes_train --protocol category --trials 2 --combine
// --block-weights auto (seeded splits, seeded cross-validation folds), and a saved model.
// Skips when the apps are not built.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "app_runner.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::test::RunResult;

namespace {

using kdes::test::lines;
using kdes::test::readAll;

/// Every regular file under `dir`, relative, sorted (temporaries are hidden and absent).
std::set<std::string> listFiles(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

/// Byte-identical, except the lines of JSON files holding a "seconds" key.
void expectSameFile(const fs::path& a, const fs::path& b, const std::string& what) {
  SCOPED_TRACE(what + ": " + a.string() + " vs " + b.string());
  ASSERT_TRUE(fs::exists(a));
  ASSERT_TRUE(fs::exists(b));
  const std::string x = readAll(a), y = readAll(b);
  ASSERT_FALSE(x.empty());
  if (a.extension() != ".json") {
    EXPECT_TRUE(x == y) << "files differ (" << x.size() << " vs " << y.size() << " bytes)";
    return;
  }
  const auto lx = lines(x), ly = lines(y);
  ASSERT_EQ(lx.size(), ly.size());
  int timing = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    if (lx[i] == ly[i]) continue;
    const bool is_timing = lx[i].find("\"seconds\":") != std::string::npos && ly[i].find("\"seconds\":") != std::string::npos;
    EXPECT_TRUE(is_timing) << "line " << i + 1 << " differs:\n  " << lx[i] << "\n  " << ly[i];
    timing += is_timing;
  }
  EXPECT_LE(timing, 1) << "only the evaluation's wall time may differ";
  // And the parsed documents agree once "seconds" is removed (numbers compared exactly).
  auto jx = nlohmann::json::parse(x), jy = nlohmann::json::parse(y);
  jx.erase("seconds");
  jy.erase("seconds");
  EXPECT_EQ(jx, jy);
}

class DeterminismTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* a : {"kdes_extract", "kdes_train"}) KDES_REQUIRE_APP(a);
    data_ = kdes::test::sourceDir() / "data" / "synthetic";
    KDES_REQUIRE_PATH(data_);
  }

  fs::path writeConfig(int seed) {
    const fs::path p = tmp_.path() / ("config-" + std::to_string(seed) + ".json");
    std::ofstream(p) << R"({"seed":)" << seed << R"(,"codebook":{"words":20,"max_frames":30,"seed":)" << seed << "}}";
    return p;
  }


  /// Extraction, evaluation and a saved model into `dest` with `threads` threads. Every
  /// run works in the same folder, then moves it to `dest`: a model records the absolute
  /// path of the feature store it was trained on (provenance), which must not differ.
  void pipeline(const fs::path& dest, int threads, int seed = 7, const std::string& stage = "all") {
    pipelineIn(tmp_.path() / "work", threads, seed, stage);
    fs::rename(tmp_.path() / "work", dest);
  }
  void pipelineIn(const fs::path& out, int threads, int seed, const std::string& stage) {
    const std::string t = std::to_string(threads);
    const RunResult e = run("kdes_extract", {data_.string(), "-o", out.string(), "--descriptors", "depth-gradient,kpca,size,color",
                                             "--config", writeConfig(seed).string(), "--category", "box,mug", "--subsample",
                                             "2", "--batch", "8", "--threads", t, "--stage", stage});
    ASSERT_EQ(e.exit_code, 0) << e.output;
    if (stage != "all") return;
    const std::string s = std::to_string(seed);
    const RunResult ev = run("kdes_train", {out.string(), "--protocol", "category", "--trials", "2", "--combine", "--block-weights",
                                            "auto", "--seed", s, "--json", (out / "metrics.json").string(), "--report",
                                            (out / "report").string(), "--threads", t});
    ASSERT_EQ(ev.exit_code, 0) << ev.output;
    const RunResult m = run("kdes_train", {out.string(), "--combine", "--seed", s, "--save-model", (out / "model.h5").string(),
                                           "--threads", t});
    ASSERT_EQ(m.exit_code, 0) << m.output;
  }

  kdes::test::TempDir tmp_{"kdes_determinism"};
  fs::path data_;
  kdes::test::AppRunner run{tmp_.path()};
};

TEST_F(DeterminismTest, StoresModelsAndReportsAreBitIdenticalAcrossThreadsAndRuns) {
  const fs::path one = tmp_.path() / "threads-1", two = tmp_.path() / "threads-2", again = tmp_.path() / "threads-2-again";
  pipeline(one, 1);
  pipeline(two, 2);
  pipeline(again, 2);
  if (HasFatalFailure()) return;

  const auto files = listFiles(one);
  for (const char* f : {"features.h5", "codebooks.h5", "model.h5", "metrics.json", "report/report.md"})
    ASSERT_TRUE(files.count(f)) << f << " not written";
  EXPECT_GE(files.size(), 10u);  // parts, plots
  EXPECT_EQ(files, listFiles(two));
  EXPECT_EQ(files, listFiles(again));
  for (const auto& f : files) {
    expectSameFile(one / f, two / f, "1 vs 2 threads");
    expectSameFile(two / f, again / f, "two runs, same seed");
  }

  // The comparison can fail: other seeds give other codebooks and other splits.
  const fs::path other = tmp_.path() / "seed-8";
  pipeline(other, 2, 8, "codebooks");
  EXPECT_NE(readAll(one / "codebooks.h5"), readAll(other / "codebooks.h5")) << "the codebook seed has no effect?";
  const RunResult ev = run("kdes_train", {one.string(), "--protocol", "category", "--trials", "2", "--seed", "8", "--json",
                                          (other / "metrics.json").string(), "--threads", "2"});
  ASSERT_EQ(ev.exit_code, 0) << ev.output;
  const auto a = nlohmann::json::parse(readAll(one / "metrics.json"));
  const auto b = nlohmann::json::parse(readAll(other / "metrics.json"));
  EXPECT_NE(a["splits"], b["splits"]) << "the split seed has no effect?";
}

}  // namespace
