#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "kdes/features/cloud_grid.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/extraction.h"
#include "kdes/pipeline/extractor.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using namespace kdes::pipeline;

namespace {

// A small dataset of `n` frames per video of two instances; frame "bad_frame" (if asked)
// has a truncated depth PNG.
void writeDataset(const fs::path& root, int n, bool with_bad = false) {
  for (const char* inst : {"apple_1", "ball_1"}) {
    const std::string cat = std::string(inst).substr(0, std::string(inst).find('_'));
    const fs::path dir = root / cat / inst;
    fs::create_directories(dir);
    for (int v : {1, 2})
      for (int f = 1; f <= n; ++f) {
        const std::string stem = std::string(inst) + "_" + std::to_string(v) + "_" + std::to_string(f);
        cv::Mat depth(10 + f, 12, CV_16UC1, cv::Scalar(500 + 10 * f + v));
        cv::imwrite((dir / (stem + "_depthcrop.png")).string(), depth);
      }
  }
  if (with_bad) {
    const fs::path p = root / "apple/apple_1/apple_1_1_3_depthcrop.png";
    fs::resize_file(p, fs::file_size(p) / 2);
  }
}

std::map<std::string, Eigen::VectorXf> fakeFeatures(const kdes::frames::RGBDFrame& f) {
  Eigen::VectorXf a(3), b(2);
  a << static_cast<float>(cv::mean(f.depth)[0]), static_cast<float>(f.depth.rows), static_cast<float>(f.id.video);
  b << static_cast<float>(f.id.frame), 1.f;
  return {{"alpha", a}, {"beta", b}};
}

ExtractionOptions options(const fs::path& out) {
  ExtractionOptions o;
  o.output_dir = out.string();
  o.batch_size = 3;
  o.config = {{"descriptors", "fake"}};
  o.log = [](const std::string&) {};
  return o;
}

void expectSameStore(const FeatureStore& a, const FeatureStore& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) EXPECT_EQ(a.frames[i], b.frames[i]);
  ASSERT_EQ(a.features.size(), b.features.size());
  for (const auto& [name, m] : a.features) EXPECT_EQ((m - b.features.at(name)).cwiseAbs().maxCoeff(), 0.f) << name;
  EXPECT_EQ(a.failed_frames, b.failed_frames);
}

}  // namespace

TEST(Extraction, WritesAStoreInNaturalFrameOrder) {
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 4);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  const auto sum = runExtraction(ds, fakeFeatures, options(tmp.path() / "out"));
  EXPECT_TRUE(sum.merged);
  EXPECT_EQ(sum.computed, 16);
  const FeatureStore s = FeatureStore::load(sum.store_path);
  ASSERT_EQ(s.size(), 16u);
  EXPECT_EQ(s.frames.front().name(), "apple_1_1_1");
  EXPECT_EQ(s.frames.back().name(), "ball_1_2_4");
  EXPECT_EQ(s.features.at("alpha").rows(), 3);
  EXPECT_FLOAT_EQ(s.features.at("alpha")(1, 2), 13.f);  // rows of frame 3
  EXPECT_EQ(s.config["descriptors"], "fake");
}

TEST(Extraction, ResumesAfterAnInterruptionWithAnIdenticalStore) {
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 5);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  const auto full = FeatureStore::load(runExtraction(ds, fakeFeatures, options(tmp.path() / "a")).store_path);

  auto o = options(tmp.path() / "b");
  int calls = 0;
  o.after_part = [](int done) {
    if (done >= 6) throw std::runtime_error("interrupted");
  };
  EXPECT_THROW(runExtraction(ds, fakeFeatures, o), std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp.path() / "b/features.h5"));
  // A leftover temporary of a killed write is cleaned up, not mistaken for a part.
  std::ofstream(tmp.path() / "b/parts/.part-0000009-0003.h5.tmp.abc123") << "garbage";
  o.after_part = nullptr;
  auto counting = [&](const kdes::frames::RGBDFrame& f) {
    ++calls;
    return fakeFeatures(f);
  };
  const auto sum = runExtraction(ds, counting, o);
  EXPECT_EQ(sum.already_done, 6);
  EXPECT_EQ(calls, 20 - 6);  // finished frames were not recomputed
  ASSERT_TRUE(sum.merged);
  expectSameStore(full, FeatureStore::load(sum.store_path));
  EXPECT_FALSE(fs::exists(tmp.path() / "b/parts/.part-0000009-0003.h5.tmp.abc123"));
}

TEST(Extraction, ShardsMergeToTheSameStoreAsOneRunAndThreadsDoNotMatter) {
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 5);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  auto one = options(tmp.path() / "one");
  one.threads = 1;
  const auto single = FeatureStore::load(runExtraction(ds, fakeFeatures, one).store_path);
  auto o = options(tmp.path() / "sharded");
  o.threads = 2;
  o.batch_size = 4;
  o.shard_count = 3;
  for (int i : {2, 0}) {
    o.shard_index = i;
    EXPECT_FALSE(runExtraction(ds, fakeFeatures, o).merged);
  }
  o.shard_index = 1;
  const auto last = runExtraction(ds, fakeFeatures, o);
  ASSERT_TRUE(last.merged);
  expectSameStore(single, FeatureStore::load(last.store_path));
}

// Hidden files (temporaries) left in a folder.
std::vector<std::string> hiddenFiles(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string()[0] == '.' && e.path().filename() != ".merge.lock") out.push_back(e.path().string());
  return out;
}

// The race of two shards finishing at the same moment: both write their last part, wait
// for each other (a barrier in the after-part hook), then list the parts and merge at
// once. Both must see every part; one writes features.h5 (under the merge lock) and the
// other finds it written, and the store is byte-identical to a single run's.
TEST(Extraction, TwoShardsFinishingTogetherBothSeeEveryPartAndWriteOneStore) {
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 4);  // 16 frames: 8 per shard, parts of 3 + 3 + 2
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  auto one = options(tmp.path() / "one");
  one.threads = 1;
  const auto single = kdes::test::readFileBytes(runExtraction(ds, fakeFeatures, one).store_path);
  ASSERT_FALSE(single.empty());
  for (int round = 0; round < 4; ++round) {
    const fs::path out = tmp.path() / ("race" + std::to_string(round));
    std::mutex mu;
    std::condition_variable cv;
    int arrived = 0;
    bool timed_out = false;
    ExtractionSummary sums[2];
    std::string errors[2];
    auto shard = [&](int i) {
      auto o = options(out);
      o.threads = 1;
      o.shard_count = 2;
      o.shard_index = i;
      o.after_part = [&](int done) {
        if (done < 8) return;
        std::unique_lock<std::mutex> lk(mu);
        ++arrived;
        cv.notify_all();
        if (!cv.wait_for(lk, std::chrono::seconds(20), [&] { return arrived == 2; })) timed_out = true;
      };
      try {
        sums[i] = runExtraction(ds, fakeFeatures, o);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    };
    std::thread a(shard, 0), b(shard, 1);
    a.join();
    b.join();
    ASSERT_FALSE(timed_out);
    ASSERT_EQ(errors[0], "");
    ASSERT_EQ(errors[1], "");
    EXPECT_TRUE(sums[0].merged) << "round " << round;  // each saw every part
    EXPECT_TRUE(sums[1].merged) << "round " << round;
    EXPECT_EQ(sums[0].wrote_store + sums[1].wrote_store, 1) << "round " << round << ": the store was written twice";
    EXPECT_EQ(kdes::test::readFileBytes(out / "features.h5"), single) << "round " << round;
    EXPECT_EQ(hiddenFiles(out), std::vector<std::string>{});
    EXPECT_EQ(hiddenFiles(out / "parts"), std::vector<std::string>{});
  }
}

// A shard starting while another writes a part must not delete that part's temporary
// (it would make the other shard's rename fail): a shard removes only its own.
TEST(Extraction, AStartingShardLeavesAnotherShardsPartTemporaryAlone) {
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 4);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  auto o = options(tmp.path() / "out");
  o.shard_count = 2;
  fs::create_directories(tmp.path() / "out/parts");
  const fs::path theirs = tmp.path() / "out/parts/.part-0000001-0003.h5.tmp.Ab12Cd";  // position 1: shard 2/2
  const fs::path mine = tmp.path() / "out/parts/.part-0000006-0003.h5.tmp.Ef34Gh";    // position 6: shard 1/2
  std::ofstream(theirs) << "in flight";
  std::ofstream(mine) << "killed";
  o.shard_index = 0;
  EXPECT_FALSE(runExtraction(ds, fakeFeatures, o).merged);
  EXPECT_TRUE(fs::exists(theirs));
  EXPECT_FALSE(fs::exists(mine));
  o.shard_index = 1;
  const auto last = runExtraction(ds, fakeFeatures, o);
  EXPECT_TRUE(last.merged);
  EXPECT_TRUE(last.wrote_store);
  EXPECT_FALSE(fs::exists(theirs));
}

TEST(Extraction, BadFramesAreSkippedAndReportedOrStopTheRun) {
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 4, /*with_bad=*/true);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  std::vector<std::string> messages;
  auto o = options(tmp.path() / "skip");
  o.log = [&](const std::string& m) { messages.push_back(m); };
  const auto sum = runExtraction(ds, fakeFeatures, o);
  EXPECT_EQ(sum.failed, 1);
  ASSERT_TRUE(sum.merged);
  const auto s = FeatureStore::load(sum.store_path);
  EXPECT_EQ(s.size(), 15u);
  ASSERT_EQ(s.failed_frames.size(), 1u);
  EXPECT_EQ(s.failed_frames[0], "apple_1_1_3");
  EXPECT_NE(s.failure_reasons[0].find("apple_1_1_3_depthcrop.png"), std::string::npos);
  EXPECT_NE(s.failure_reasons[0].find("truncated"), std::string::npos);
  bool reported = false;
  for (const auto& m : messages) reported |= m.find("skipped frame apple_1_1_3") != std::string::npos;
  EXPECT_TRUE(reported);

  auto f = options(tmp.path() / "fail");
  f.fail_on_error = true;
  const auto stopped = runExtraction(ds, fakeFeatures, f);
  EXPECT_TRUE(stopped.stopped_on_error);
  EXPECT_FALSE(stopped.merged);
  EXPECT_EQ(stopped.computed, 2);  // frames 1 and 2 before the bad frame 3
  EXPECT_FALSE(fs::exists(tmp.path() / "fail/features.h5"));
}

TEST(Extraction, RefusesAFolderMadeWithAnotherConfiguration) {
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 2);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  runExtraction(ds, fakeFeatures, options(tmp.path() / "out"));
  auto o = options(tmp.path() / "out");
  o.config = {{"descriptors", "other"}};
  try {
    runExtraction(ds, fakeFeatures, o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("another configuration"), std::string::npos);
  }
}

TEST(Extraction, UnwritableOutputIsAClearError) {
  // Root ignores permission bits, so the output path runs through a regular file.
  kdes::test::TempDir tmp;
  writeDataset(tmp.path() / "data", 1);
  const auto ds = kdes::frames::Dataset::scan((tmp.path() / "data").string());
  std::ofstream(tmp.path() / "file") << "x";
  try {
    runExtraction(ds, fakeFeatures, options(tmp.path() / "file" / "out"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file/out"), std::string::npos) << e.what();
  }
}

TEST(Extraction, CloudKeypointsSitAtThePackagesPositions) {
  // normalkdes_dense / sizekdes_dense store a keypoint at 1-based reference pixel + 0.5; kdes
  // passes the 0-based reference pixel + 0.5 to the pyramid (the EMK cell rule works on
  // position + 1), so every cloud descriptor's position is a grid reference pixel + 0.5.
  kdes::frames::RGBDFrame f;
  const int W = 77, H = 61;
  f.depth = cv::Mat(H, W, CV_16UC1);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      f.depth.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(700 + 0.02 * (c - 38) * (c - 38) + 3 * r);
  f.top_left = cv::Point(290, 200);
  f.has_location = true;
  const std::vector<int> grid = kdes::denseCloudGrid(W, H, 8, 40);
  LocalExtractor local(PipelineConfig(), parseDescriptorList("spin,size,kpca"));
  const FrameDescriptors d = local.extract(f);
  for (const char* name : {"spin", "size", "kpca"}) {
    const kdes::LocalDescriptors& ld = d.local.at(parseDescriptorList(name).at(0));
    ASSERT_EQ(ld.size(), static_cast<Eigen::Index>(grid.size())) << name << ": every grid keypoint is described here";
    EXPECT_EQ(ld.image_width, W);
    EXPECT_EQ(ld.image_height, H);
    for (Eigen::Index j = 0; j < ld.size(); ++j) {
      const float x = ld.positions(0, j), y = ld.positions(1, j);
      EXPECT_EQ(x - std::floor(x), 0.5f) << name;
      EXPECT_EQ(y - std::floor(y), 0.5f) << name;
      const int px = static_cast<int>(std::floor(y)) * W + static_cast<int>(std::floor(x));
      EXPECT_NE(std::find(grid.begin(), grid.end(), px), grid.end()) << name << " at " << x << ", " << y;
    }
  }
}

TEST(Extraction, ParsesShardSpecifications) {
  int i = -1, n = -1;
  parseShard("3/8", i, n);
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 8);
  for (const char* bad : {"0/4", "5/4", "1", "a/b", "1/0", "1/2/3", "2/ 3"}) EXPECT_THROW(parseShard(bad, i, n), std::invalid_argument) << bad;
}

TEST(FeatureStore, ExportsLibsvmTextWithClassList) {
  kdes::test::TempDir tmp;
  FeatureStore s;
  Eigen::VectorXf a(3);
  a << 1.5f, 0.f, -2.f;
  s.add({"ball", 1, 1, 1}, {{"x", a}});
  s.add({"apple", 1, 1, 1}, {{"x", Eigen::VectorXf::Constant(3, 1.f)}});
  const std::string p = (tmp.path() / "x.libsvm").string();
  s.exportLibsvm(p, {"x"}, false);
  std::ifstream in(p);
  std::string l1, l2;
  std::getline(in, l1);
  std::getline(in, l2);
  EXPECT_EQ(l1, "2 1:1.5 3:-2");
  EXPECT_EQ(l2, "1 1:1 2:1 3:1");
  std::ifstream c(p + ".classes");
  std::string c1;
  std::getline(c, c1);
  EXPECT_EQ(c1, "1 apple");
  EXPECT_THROW(s.exportLibsvm(p, {"y"}, false), std::invalid_argument);
}

TEST(Extraction, DepthOnlyDataGetsTheDepthOnlyCovarianceByDefault) {
  kdes::test::TempDir tmp("kdes_cov_default");
  writeDataset(tmp.path(), 2);  // depth crops only, no _crop.png
  const kdes::frames::Dataset ds = kdes::frames::Dataset::scan(tmp.str());
  ASSERT_EQ(ds.size(), 8u);
  const auto cov = parseDescriptorList("depth,covariance");
  // Default set on colourless frames: switched, with a notice naming both sets.
  PipelineConfig c;
  ASSERT_EQ(c.covariance.features, "PCIMIDNKk");
  const std::string note = adaptCovarianceToDataset(c, cov, ds);
  EXPECT_EQ(c.covariance.features, kDepthOnlyCovarianceFeatures);
  EXPECT_NE(note.find("PDNKk"), std::string::npos) << note;
  EXPECT_NE(note.find("PCIMIDNKk"), std::string::npos) << note;
  // The set used is what the stored configuration (and so the model) records.
  EXPECT_EQ(toJson(c)["covariance"]["features"], "PDNKk");
  EXPECT_EQ(configFromJson(toJson(c)).covariance.features, "PDNKk");
  // Not asked for covariance, or a set chosen by the user: nothing changes.
  PipelineConfig d;
  EXPECT_EQ(adaptCovarianceToDataset(d, parseDescriptorList("depth"), ds), "");
  EXPECT_EQ(d.covariance.features, "PCIMIDNKk");
  PipelineConfig e;
  e.covariance.features = "PN";
  EXPECT_EQ(adaptCovarianceToDataset(e, cov, ds), "");
  EXPECT_EQ(e.covariance.features, "PN");
  // One frame with a colour image: the default (colour) set stays.
  cv::imwrite((tmp.path() / "apple/apple_1/apple_1_1_1_crop.png").string(), cv::Mat(11, 12, CV_8UC3, cv::Scalar(9, 90, 200)));
  const kdes::frames::Dataset ds2 = kdes::frames::Dataset::scan(tmp.str());
  PipelineConfig f;
  EXPECT_EQ(adaptCovarianceToDataset(f, cov, ds2), "");
  EXPECT_EQ(f.covariance.features, "PCIMIDNKk");
}
