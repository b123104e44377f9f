#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "kdes/frames/dataset.h"
#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::frames::Dataset;
using kdes::frames::DatasetFilter;

namespace {

void touchFrame(const fs::path& dir, const std::string& stem, bool depth = true) {
  fs::create_directories(dir);
  if (depth) cv::imwrite((dir / (stem + "_depthcrop.png")).string(), cv::Mat(4, 4, CV_16UC1, cv::Scalar(700)));
  cv::imwrite((dir / (stem + "_crop.png")).string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
}

}  // namespace

TEST(Dataset, ScansCategoryInstanceLayoutInNaturalOrder) {
  kdes::test::TempDir tmp;
  const fs::path r = tmp.path();
  for (int f : {10, 9, 1, 2}) touchFrame(r / "apple/apple_10", "apple_10_1_" + std::to_string(f));
  touchFrame(r / "apple/apple_2", "apple_2_4_1");
  touchFrame(r / "apple/apple_2", "apple_2_1_1");
  touchFrame(r / "coffee_mug/coffee_mug_1", "coffee_mug_1_2_5");
  const Dataset ds = Dataset::scan(r.string());
  std::vector<std::string> names;
  for (const auto& e : ds.entries()) names.push_back(e.id.name());
  EXPECT_EQ(names, (std::vector<std::string>{"apple_2_1_1", "apple_2_4_1", "apple_10_1_1", "apple_10_1_2",
                                             "apple_10_1_9", "apple_10_1_10", "coffee_mug_1_2_5"}));
  EXPECT_EQ(ds.categories(), (std::vector<std::string>{"apple", "coffee_mug"}));
  EXPECT_EQ(ds.instances(), (std::vector<std::string>{"apple_2", "apple_10", "coffee_mug_1"}));
  EXPECT_TRUE(ds.malformed().empty());
}

// A subset assembled from symlinks to instance folders (and a symlinked category
// folder) is scanned like the real folders; a link back to an ancestor (a loop) and a
// second link to a folder already listed add nothing.
TEST(Dataset, FollowsSymlinkedFoldersWithLoopProtection) {
  kdes::test::TempDir tmp;
  const fs::path real = tmp.path() / "real", subset = tmp.path() / "subset";
  touchFrame(real / "apple/apple_1", "apple_1_1_1");
  touchFrame(real / "apple/apple_1", "apple_1_1_2");
  touchFrame(real / "ball/ball_2", "ball_2_1_1");
  touchFrame(real / "cap/cap_1", "cap_1_4_7");
  fs::create_directories(subset / "apple");
  fs::create_directory_symlink(real / "apple/apple_1", subset / "apple/apple_1");
  fs::create_directories(subset / "ball");
  fs::create_directory_symlink(real / "ball/ball_2", subset / "ball/ball_2");
  fs::create_directory_symlink(real / "cap", subset / "cap");                   // a whole category
  fs::create_directory_symlink(subset, subset / "apple/loop");                  // loop to the root
  fs::create_directory_symlink(real / "ball/ball_2", subset / "ball/ball_2_again");  // same folder twice
  fs::create_directory_symlink(tmp.path() / "nowhere", subset / "dangling");     // a dangling link
  const Dataset ds = Dataset::scan(subset.string());
  std::vector<std::string> names;
  for (const auto& e : ds.entries()) names.push_back(e.id.name());
  EXPECT_EQ(names, (std::vector<std::string>{"apple_1_1_1", "apple_1_1_2", "ball_2_1_1", "cap_1_4_7"}));
  for (const auto& e : ds.entries()) EXPECT_TRUE(fs::exists(e.paths.depth)) << e.paths.depth;
  EXPECT_TRUE(ds.malformed().empty());
}

TEST(Dataset, ScansAFlatFolderAndReportsMalformedNames) {
  kdes::test::TempDir tmp;
  touchFrame(tmp.path(), "ball_1_1_1");
  touchFrame(tmp.path(), "ball_1_1_2");
  touchFrame(tmp.path(), "junk_name");                  // does not parse
  touchFrame(tmp.path(), "ball_1_1_3", /*depth=*/false);  // colour without depth
  std::ofstream(tmp.path() / "notes.txt") << "hello";
  std::ofstream(tmp.path() / "README.md") << "ignored: not a frame file type";
  const Dataset ds = Dataset::scan(tmp.str());
  EXPECT_EQ(ds.size(), 2u);
  ASSERT_EQ(ds.malformed().size(), 4u);  // junk_name x2 files, notes.txt, ball_1_1_3_crop.png
  std::ostringstream os;
  ds.printSummary(os);
  EXPECT_NE(os.str().find("do not parse"), std::string::npos);
  EXPECT_NE(os.str().find("junk_name_crop.png"), std::string::npos);
}

TEST(Dataset, AnythingNamedLikeAFrameFileIsKeptSoLoadingCanReportIt) {
  // A folder or a dangling link in place of a frame file must not make the frame vanish:
  // the scan keeps the path, loadFrame then names it as a bad frame.
  kdes::test::TempDir tmp;
  const fs::path d = tmp.path() / "box" / "box_1";
  touchFrame(d, "box_1_1_1");
  touchFrame(d, "box_1_1_2");
  fs::remove(d / "box_1_1_2_depthcrop.png");
  fs::create_directory(d / "box_1_1_2_depthcrop.png");  // a folder in place of the depth
  touchFrame(d, "box_1_1_3");
  fs::remove(d / "box_1_1_3_crop.png");
  fs::create_symlink(d / "gone.png", d / "box_1_1_3_crop.png");  // a dangling link for the colour
  fs::create_directories(d / "images.png" / "deeper");  // an ordinary folder, even if named *.png
  touchFrame(d / "images.png" / "deeper", "box_1_2_1");
  const Dataset ds = Dataset::scan(tmp.str());
  ASSERT_EQ(ds.size(), 4u);
  EXPECT_EQ(ds.entries()[1].id.name(), "box_1_1_2");
  EXPECT_EQ(ds.entries()[1].paths.depth, (d / "box_1_1_2_depthcrop.png").string());
  EXPECT_EQ(ds.entries()[2].paths.color, (d / "box_1_1_3_crop.png").string());
  EXPECT_EQ(ds.entries()[3].id.name(), "box_1_2_1");
  EXPECT_TRUE(ds.malformed().empty());
  EXPECT_THROW(kdes::frames::loadFrame(ds.entries()[1].paths), kdes::frames::FrameError);
  EXPECT_THROW(kdes::frames::loadFrame(ds.entries()[2].paths), kdes::frames::FrameError);
  EXPECT_NO_THROW(kdes::frames::loadFrame(ds.entries()[0].paths));
}

TEST(Dataset, MissingRootIsAnError) {
  EXPECT_THROW(Dataset::scan("/nonexistent/kdes/dataset"), kdes::frames::FrameError);
  try {
    Dataset::scan("/nonexistent/kdes/dataset");
  } catch (const kdes::frames::FrameError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/kdes/dataset"), std::string::npos);
  }
}

TEST(Dataset, SubsamplesEveryKthFramePerVideoAndFilters) {
  kdes::test::TempDir tmp;
  for (int v : {1, 2, 4})
    for (int f = 1; f <= 12; ++f) touchFrame(tmp.path() / "apple/apple_1", "apple_1_" + std::to_string(v) + "_" + std::to_string(f));
  for (int f = 1; f <= 3; ++f) touchFrame(tmp.path() / "ball/ball_1", "ball_1_1_" + std::to_string(f));
  const Dataset ds = Dataset::scan(tmp.str());
  EXPECT_EQ(ds.size(), 39u);
  DatasetFilter f;
  f.subsample = 5;
  const Dataset sub = ds.filtered(f);
  std::vector<std::string> names;
  for (const auto& e : sub.entries()) names.push_back(e.id.name());
  // Frames 1, 6, 11 of each apple video (as the reference's "every 5th frame"), frame 1 of ball.
  EXPECT_EQ(names, (std::vector<std::string>{"apple_1_1_1", "apple_1_1_6", "apple_1_1_11", "apple_1_2_1", "apple_1_2_6",
                                             "apple_1_2_11", "apple_1_4_1", "apple_1_4_6", "apple_1_4_11",
                                             "ball_1_1_1"}));
  DatasetFilter g;
  g.videos = {2};
  g.categories = {"apple"};
  EXPECT_EQ(ds.filtered(g).size(), 12u);
  DatasetFilter h;
  h.instances = {"ball_1"};
  EXPECT_EQ(ds.filtered(h).size(), 3u);
}

TEST(Dataset, FindsTheSharedSample) {
  const fs::path root = kdes::test::sharedData("rgbd-object-sample");
  KDES_REQUIRE_PATH(root);
  const Dataset ds = Dataset::scan(root.string());
  EXPECT_EQ(ds.size(), 2978u);
  EXPECT_EQ(ds.categories().size(), 10u);
  EXPECT_EQ(ds.instances().size(), 13u);
  EXPECT_TRUE(ds.malformed().empty());
  std::ostringstream os;
  ds.printSummary(os);
  EXPECT_NE(os.str().find("apple_5"), std::string::npos);
  DatasetFilter f;
  f.subsample = 5;
  f.instances = {"apple_1", "apple_3", "apple_5", "ball_1"};
  // The reference's instance experiment used 537 frames (every 5th frame of these four).
  EXPECT_EQ(ds.filtered(f).size(), 537u);
}

TEST(Dataset, ReadsTheDepthOnlySampleWithFallbacks) {
  const fs::path root = kdes::test::sharedData("rgbd-object-depthonly-sample");
  KDES_REQUIRE_PATH(root);
  const Dataset ds = Dataset::scan(root.string());
  EXPECT_EQ(ds.size(), 324u);
  EXPECT_EQ(ds.categories().size(), 51u);
  const auto f = ds.load(0);
  EXPECT_TRUE(f.color.empty());
  EXPECT_TRUE(f.has_location);
  EXPECT_EQ(cv::countNonZero(f.mask), cv::countNonZero(f.depth));
  EXPECT_FALSE(f.warnings.empty());
}
