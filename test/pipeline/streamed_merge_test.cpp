// The final merge of runExtraction streams features.h5 (io::ModelArchiveWriter, one part in
// memory at a time). It must write exactly the store the in-memory merge wrote for the
// same parts (append in part-name order + sortFrames + FeatureStore::save): same frames,
// failures, config and feature values, here even the same bytes; with rows arriving out
// of order (shards), duplicate frames (the first part in name order wins) and failures.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "kdes/io/model_archive.h"
#include "kdes/pipeline/extraction.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using namespace kdes::pipeline;

namespace {

// Two instances x two videos x `n` frames; frame apple_1_1_3's depth PNG is truncated.
void writeDataset(const fs::path& root, int n) {
  for (const char* inst : {"apple_1", "ball_1"}) {
    const std::string cat = std::string(inst).substr(0, std::string(inst).find('_'));
    const fs::path dir = root / cat / inst;
    fs::create_directories(dir);
    for (int v : {1, 2})
      for (int f = 1; f <= n; ++f) {
        const std::string stem = std::string(inst) + "_" + std::to_string(v) + "_" + std::to_string(f);
        cv::Mat depth(10 + f, 12 + v, CV_16UC1, cv::Scalar(500 + 10 * f + v));
        cv::imwrite((dir / (stem + "_depthcrop.png")).string(), depth);
      }
  }
  const fs::path bad = root / "apple/apple_1/apple_1_1_3_depthcrop.png";
  fs::resize_file(bad, fs::file_size(bad) / 2);
}

std::map<std::string, Eigen::VectorXf> fakeFeatures(const kdes::frames::RGBDFrame& f) {
  Eigen::VectorXf a(3), b(5);
  a << static_cast<float>(cv::mean(f.depth)[0]), static_cast<float>(f.depth.rows), static_cast<float>(f.id.video);
  for (int i = 0; i < 5; ++i) b(i) = static_cast<float>(f.id.frame * 100 + f.depth.cols * 10 + i) / 7.f;
  return {{"alpha", a}, {"beta", b}};
}

ExtractionOptions options(const fs::path& out) {
  ExtractionOptions o;
  o.output_dir = out.string();
  o.batch_size = 4;
  o.threads = 2;
  o.config = {{"descriptors", "fake"}};
  o.log = [](const std::string&) {};
  return o;
}

std::vector<char> readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

/// What kdes_extract's merge wrote before it streamed: every part in name order appended,
/// sorted (duplicates dropped, first kept), saved whole from memory.
void inMemoryMerge(const fs::path& parts, const fs::path& out) {
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(parts))
    if (e.path().filename().string().rfind("part-", 0) == 0 && e.path().extension() == ".h5") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  FeatureStore merged;
  for (const auto& p : paths) merged.append(FeatureStore::load(p.string()));
  merged.sortFrames();
  merged.save(out.string());
}

void expectSameStore(const FeatureStore& a, const FeatureStore& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) EXPECT_EQ(a.frames[i], b.frames[i]) << i;
  ASSERT_EQ(a.features.size(), b.features.size());
  for (const auto& [name, m] : a.features) {
    const Eigen::MatrixXf& o = b.features.at(name);
    ASSERT_EQ(m.rows(), o.rows()) << name;
    ASSERT_EQ(m.cols(), o.cols()) << name;
    EXPECT_EQ(0, std::memcmp(m.data(), o.data(), sizeof(float) * static_cast<std::size_t>(m.size()))) << name;
  }
  EXPECT_EQ(a.failed_frames, b.failed_frames);
  EXPECT_EQ(a.failure_reasons, b.failure_reasons);
  EXPECT_EQ(a.config, b.config);
}

}  // namespace

TEST(StreamedMerge, WritesTheStoreOfTheInMemoryMergeWithShardsDuplicatesAndFailures) {
  kdes::test::TempDir tmp("streamed_merge");
  writeDataset(tmp.path() / "data", 6);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  const fs::path out = tmp.path() / "out";
  auto o = options(out);
  o.shard_count = 3;  // shard i holds frames i, i+3, ...: every part's rows are scattered
  for (int i : {2, 0}) {
    o.shard_index = i;
    ASSERT_FALSE(runExtraction(ds, fakeFeatures, o).merged);
  }
  // Two extra parts repeating frames of the others with other values: the one sorting
  // first by name wins over the shards' values, the one sorting last loses.
  const FeatureStore shard0 = FeatureStore::load((out / "parts/part-0000000-0004.h5").string());
  ASSERT_EQ(shard0.size(), 4u);
  for (const char* name : {"part-0000000-0000.h5", "part-9999999-0002.h5"}) {
    FeatureStore dup;
    dup.config = o.config;
    for (std::size_t k : {1, 3}) {
      auto f = fakeFeatures(kdes::frames::RGBDFrame{});
      f["alpha"] = shard0.features.at("alpha").col(static_cast<Eigen::Index>(k)) * (name[5] == '0' ? -1.f : 3.f);
      f["beta"] = shard0.features.at("beta").col(static_cast<Eigen::Index>(k)) + Eigen::VectorXf::Constant(5, 0.5f);
      dup.add(shard0.frames[k], f);
    }
    dup.save((out / "parts" / name).string());
  }
  o.shard_index = 1;
  const auto last = runExtraction(ds, fakeFeatures, o);
  ASSERT_TRUE(last.merged);
  inMemoryMerge(out / "parts", tmp.path() / "in-memory.h5");

  const FeatureStore streamed = FeatureStore::load(last.store_path);
  const FeatureStore reference = FeatureStore::load((tmp.path() / "in-memory.h5").string());
  EXPECT_EQ(streamed.size(), 23u);  // 24 frames, one bad
  ASSERT_EQ(streamed.failed_frames, std::vector<std::string>{"apple_1_1_3"});
  expectSameStore(streamed, reference);
  EXPECT_TRUE(readBytes(last.store_path) == readBytes(tmp.path() / "in-memory.h5"))
      << "the streamed store is not byte-identical to the in-memory one";
  // The duplicates really were resolved: the first part by name gave frame shard0.frames[1].
  const auto it = std::find(streamed.frames.begin(), streamed.frames.end(), shard0.frames[1]);
  ASSERT_NE(it, streamed.frames.end());
  const auto col = static_cast<Eigen::Index>(it - streamed.frames.begin());
  EXPECT_EQ(streamed.features.at("alpha")(0, col), -shard0.features.at("alpha")(0, 1));
  // Frames are in natural order.
  EXPECT_EQ(streamed.frames.front().name(), "apple_1_1_1");
  EXPECT_EQ(streamed.frames.back().name(), "ball_1_2_6");
}

TEST(StreamedMerge, AKilledMergesTemporaryIsRemovedAndThePreviousStoreReplaced) {
  kdes::test::TempDir tmp("streamed_merge");
  writeDataset(tmp.path() / "data", 3);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  const fs::path out = tmp.path() / "out";
  const auto first = runExtraction(ds, fakeFeatures, options(out));
  ASSERT_TRUE(first.merged);
  const std::vector<char> before = readBytes(first.store_path);
  // What a merge killed while writing leaves: a hidden temporary nobody holds.
  std::ofstream(out / ".features.h5.tmp.Kill3d") << std::string(4096, 'x');
  const auto again = runExtraction(ds, fakeFeatures, options(out));  // everything done: merges again
  ASSERT_TRUE(again.merged);
  EXPECT_EQ(again.already_done, 12);
  EXPECT_FALSE(fs::exists(out / ".features.h5.tmp.Kill3d"));
  EXPECT_TRUE(readBytes(again.store_path) == before);
  for (const auto& e : fs::directory_iterator(out)) EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
}
