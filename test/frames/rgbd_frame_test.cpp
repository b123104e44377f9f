#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "kdes/frames/dataset.h"
#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::frames::FrameError;
using kdes::frames::FramePaths;
using kdes::frames::loadFrame;

namespace {

// Writes a small valid frame <dir>/<stem>_* and returns its paths.
FramePaths writeFrame(const fs::path& dir, const std::string& stem, int w = 20, int h = 15) {
  cv::Mat color(h, w, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat depth(h, w, CV_16UC1, cv::Scalar(800));
  depth(cv::Rect(0, 0, 3, 3)).setTo(0);
  cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(5, 5, 6, 4)).setTo(1);  // the dataset stores 0/1
  const FramePaths p = FramePaths::forCrop(dir.string(), stem);
  cv::imwrite(p.color, color);
  cv::imwrite(p.depth, depth);
  cv::imwrite(p.mask, mask);
  std::ofstream(p.location) << "276,212\n";
  return p;
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Expects loadFrame to throw a FrameError of `kind` whose message names `file` and holds `words`.
void expectFrameError(const FramePaths& p, FrameError::Kind kind, const std::string& file, const std::string& words) {
  try {
    loadFrame(p);
    FAIL() << "expected a FrameError mentioning " << words;
  } catch (const FrameError& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
    EXPECT_EQ(e.path(), file);
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(RGBDFrame, LoadsAValidFrameAndNormalisesTheMask) {
  kdes::test::TempDir tmp;
  const FramePaths p = writeFrame(tmp.path(), "coffee_mug_3_2_17");
  const auto f = loadFrame(p);
  EXPECT_EQ(f.id.category, "coffee_mug");
  EXPECT_EQ(f.id.instance, 3);
  EXPECT_EQ(f.id.video, 2);
  EXPECT_EQ(f.id.frame, 17);
  EXPECT_EQ(f.color.type(), CV_8UC3);
  EXPECT_EQ(f.color.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));  // BGR, as written
  EXPECT_EQ(f.depth.type(), CV_16UC1);
  EXPECT_EQ(f.depth.at<std::uint16_t>(10, 10), 800);
  EXPECT_EQ(f.mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(f.mask), 24);
  EXPECT_EQ(f.mask.at<std::uint8_t>(6, 6), 255);
  EXPECT_TRUE(f.has_location);
  EXPECT_EQ(f.top_left, cv::Point(275, 211));  // 1-based "276,212" -> 0-based
  EXPECT_TRUE(f.warnings.empty());
}

TEST(RGBDFrame, MissingOptionalFilesFallBackWithWarnings) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  fs::remove(p.color);
  fs::remove(p.mask);
  fs::remove(p.location);
  const auto f = loadFrame(p);
  EXPECT_TRUE(f.color.empty());
  EXPECT_EQ(cv::countNonZero(f.mask), cv::countNonZero(f.depth));  // mask = depth > 0
  EXPECT_FALSE(f.has_location);
  EXPECT_EQ(f.top_left, cv::Point(320 - 10, 240 - 7));
  EXPECT_EQ(f.warnings.size(), 3u);
}

TEST(RGBDFrame, MissingDepthIsAnErrorNamingTheFile) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  fs::remove(p.depth);
  expectFrameError(p, FrameError::Kind::MissingFile, p.depth, "does not exist");
}

TEST(RGBDFrame, TruncatedPngIsAnError) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1", 64, 64);
  auto bytes = kdes::frames::readFileBytes(p.depth);
  bytes.resize(bytes.size() / 2);
  writeBytes(p.depth, bytes);
  expectFrameError(p, FrameError::Kind::CorruptImage, p.depth, "truncated");
  // Cutting only the last byte is caught too.
  FramePaths q = writeFrame(tmp.path(), "apple_1_1_2", 64, 64);
  bytes = kdes::frames::readFileBytes(q.color);
  bytes.pop_back();
  writeBytes(q.color, bytes);
  expectFrameError(q, FrameError::Kind::CorruptImage, q.color, "truncated");
}

TEST(RGBDFrame, CorruptOrEmptyFilesAreErrors) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  writeBytes(p.depth, {});
  expectFrameError(p, FrameError::Kind::CorruptImage, p.depth, "empty");
  writeBytes(p.depth, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
  expectFrameError(p, FrameError::Kind::CorruptImage, p.depth, "not a decodable image");
  // A PNG whose body is garbled but whose end is intact.
  FramePaths q = writeFrame(tmp.path(), "apple_1_1_2", 64, 64);
  auto bytes = kdes::frames::readFileBytes(q.depth);
  for (std::size_t i = 40; i < bytes.size() - 20; ++i) bytes[i] ^= 0x5a;
  writeBytes(q.depth, bytes);
  expectFrameError(q, FrameError::Kind::CorruptImage, q.depth, "corrupt PNG");
}

TEST(RGBDFrame, EightBitOrColourDepthIsAWrongTypeError) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  cv::imwrite(p.depth, cv::Mat(15, 20, CV_8UC1, cv::Scalar(90)));
  expectFrameError(p, FrameError::Kind::WrongType, p.depth, "8-bit");
  cv::imwrite(p.depth, cv::Mat(15, 20, CV_8UC3, cv::Scalar(1, 2, 3)));
  expectFrameError(p, FrameError::Kind::WrongType, p.depth, "colour image");
  // Colour and depth swapped: the colour slot gets 16-bit grey.
  FramePaths q = writeFrame(tmp.path(), "apple_1_1_2");
  cv::imwrite(q.color, cv::Mat(15, 20, CV_16UC1, cv::Scalar(900)));
  expectFrameError(q, FrameError::Kind::WrongType, q.color, "expected 8-bit RGB");
}

TEST(RGBDFrame, SizeMismatchIsAnError) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  cv::imwrite(p.mask, cv::Mat(16, 20, CV_8UC1, cv::Scalar(1)));
  expectFrameError(p, FrameError::Kind::SizeMismatch, p.mask, "20x16");
  FramePaths q = writeFrame(tmp.path(), "apple_1_1_2");
  cv::imwrite(q.color, cv::Mat(15, 21, CV_8UC3, cv::Scalar(1, 2, 3)));
  expectFrameError(q, FrameError::Kind::SizeMismatch, q.color, "21x15");
}

TEST(RGBDFrame, BadLocationFilesAreErrors) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  for (const char* text : {"", "276", "276;212", "a,b", "0,5", "5,-1", "276,212,3", "276,212 junk"}) {
    std::ofstream(p.location, std::ios::trunc) << text;
    expectFrameError(p, FrameError::Kind::BadLocation, p.location, "");
  }
  std::ofstream(p.location, std::ios::trunc) << " 3 , 4 \r\n";
  EXPECT_EQ(loadFrame(p).top_left, cv::Point(2, 3));
}

TEST(RGBDFrame, UnparsableNameIsAnError) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "notaframe");
  expectFrameError(p, FrameError::Kind::BadName, p.depth, "does not parse");
}

TEST(RGBDFrame, DirectoryInPlaceOfAFileIsUnreadable) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  fs::remove(p.depth);
  fs::create_directory(p.depth);
  expectFrameError(p, FrameError::Kind::Unreadable, p.depth, "directory");
}

TEST(RGBDFrame, DanglingLinkInPlaceOfAnOptionalFileIsAnError) {
  // Absent colour/mask/_loc.txt take the fallback; a dangling link there is not "absent".
  kdes::test::TempDir tmp;
  for (int which = 0; which < 3; ++which) {
    FramePaths p = writeFrame(tmp.path(), "apple_1_1_" + std::to_string(which + 1));
    const std::string& file = which == 0 ? p.color : which == 1 ? p.mask : p.location;
    fs::remove(file);
    fs::create_symlink(file + ".gone", file);
    expectFrameError(p, FrameError::Kind::MissingFile, file, "dangling symbolic link");
    // The same path genuinely absent: the documented fallback, with a warning.
    fs::remove(file);
    const auto f = loadFrame(p);
    EXPECT_EQ(f.warnings.size(), 1u);
  }
  // A link to a good file is followed as before.
  FramePaths q = writeFrame(tmp.path(), "apple_1_1_9");
  fs::rename(q.color, q.color + ".real");
  fs::create_symlink(q.color + ".real", q.color);
  EXPECT_TRUE(loadFrame(q).hasColor());
}

TEST(RGBDFrame, FolderOrPipeInPlaceOfAnOptionalFileIsAnError) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  fs::remove(p.color);
  fs::create_directory(p.color);
  expectFrameError(p, FrameError::Kind::Unreadable, p.color, "directory");
  FramePaths q = writeFrame(tmp.path(), "apple_1_1_2");
  fs::remove(q.mask);
  ASSERT_EQ(::mkfifo(q.mask.c_str(), 0600), 0);
  expectFrameError(q, FrameError::Kind::Unreadable, q.mask, "named pipe");  // never blocks on open
}

TEST(RGBDFrame, NoValidDepthIsAnError) {
  kdes::test::TempDir tmp;
  FramePaths p = writeFrame(tmp.path(), "apple_1_1_1");
  cv::imwrite(p.depth, cv::Mat(15, 20, CV_16UC1, cv::Scalar(0)));
  expectFrameError(p, FrameError::Kind::NoDepth, p.depth, "no valid depth");
  fs::remove(p.mask);  // also without a mask (depth-only data)
  expectFrameError(p, FrameError::Kind::NoDepth, p.depth, "no valid depth");
  // Depth only outside the mask: nothing of the object has depth.
  FramePaths q = writeFrame(tmp.path(), "apple_1_1_2");
  cv::Mat d(15, 20, CV_16UC1, cv::Scalar(800));
  d(cv::Rect(5, 5, 6, 4)).setTo(0);  // exactly the mask's rectangle
  cv::imwrite(q.depth, d);
  expectFrameError(q, FrameError::Kind::NoDepth, q.depth, "inside the mask " + q.mask);
  // One valid pixel inside the mask is enough.
  d.at<std::uint16_t>(6, 6) = 700;
  cv::imwrite(q.depth, d);
  EXPECT_NO_THROW(loadFrame(q));
}

TEST(RGBDFrame, LoadsRealFramesOfTheSharedSample) {
  const fs::path root = kdes::test::sharedData("rgbd-object-sample");
  KDES_REQUIRE_PATH(root);
  const auto p = FramePaths::forCrop((root / "apple/apple_1").string(), "apple_1_1_1");
  const auto f = loadFrame(p);
  EXPECT_EQ(f.color.type(), CV_8UC3);
  EXPECT_EQ(f.depth.type(), CV_16UC1);
  EXPECT_EQ(f.color.size(), f.depth.size());
  EXPECT_TRUE(f.has_location);
  EXPECT_TRUE(f.warnings.empty());
  double lo, hi;
  cv::minMaxLoc(f.depth, &lo, &hi, nullptr, nullptr, f.depth > 0);
  EXPECT_GT(lo, 300);  // millimetres, a table-top scene
  EXPECT_LT(hi, 4000);
  // The 1-bit mask holds 0/1 on disk (libpng through OpenCV expands it to 0/255);
  // normalised to 0/255 with the same support.
  const cv::Mat raw = cv::imread(p.mask, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(raw), cv::countNonZero(f.mask));
  EXPECT_GT(cv::countNonZero(f.mask), 100);
  double mlo, mhi;
  cv::minMaxLoc(f.mask, &mlo, &mhi);
  EXPECT_EQ(mhi, 255.0);
}

TEST(RGBDFrame, LocIsOneBasedColumnRowOfTheCropInTheFullFrame) {
  // Confirms the _loc.txt convention on the full 640x480 frames: crop == full[y-1.., x-1..].
  const fs::path full = kdes::test::sharedData("rgbd-object-fullframe-sample");
  const fs::path crops = kdes::test::sharedData("rgbd-object-sample");
  KDES_REQUIRE_PATH(full);
  KDES_REQUIRE_PATH(crops);
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(full)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 10 || name.substr(name.size() - 10) != "_depth.png") continue;
    const std::string stem = name.substr(0, name.size() - 10);
    const auto id = kdes::frames::parseFrameId(stem);
    ASSERT_TRUE(id);
    const fs::path crop_dir = crops / id->category / id->instanceName();
    if (!fs::exists(crop_dir / (stem + "_depthcrop.png"))) continue;
    const auto f = loadFrame(FramePaths::forCrop(crop_dir.string(), stem));
    const cv::Mat full_depth = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    const cv::Mat full_color = cv::imread((e.path().parent_path() / (stem + ".png")).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(full_depth.size(), cv::Size(640, 480));
    const cv::Rect roi(f.top_left.x, f.top_left.y, f.width(), f.height());
    EXPECT_EQ(cv::norm(full_depth(roi), f.depth, cv::NORM_INF), 0.0) << stem;
    EXPECT_EQ(cv::norm(full_color(roi), f.color, cv::NORM_INF), 0.0) << stem;
    // One pixel off in either direction does not match.
    const cv::Rect shifted(roi.x + 1, roi.y, roi.width, roi.height);
    EXPECT_GT(cv::norm(full_depth(shifted), f.depth, cv::NORM_INF), 0.0) << stem;
    ++checked;
  }
  EXPECT_EQ(checked, 11);
}
