// The dataset's own point clouds (rgbd-object-pcd-sample: ball_1_1_1, cap_1_1_1,
// cell_phone_1_1_1, cereal_box_1_1_1) against the PNG frames of the same views
// (rgbd-object-sample), with two category models trained on the real sample through the
// built apps (every 40th frame, every descriptor, 64 words): the default one (whole crops,
// background included, the package's) and an object-only one (kdes_extract --object-only).
//
// A PCD holds the object's points only: the points of the mask shifted by one pixel
// (SOURCE.md's quirk: a point at (r, c) iff depth[r, c] > 0 and mask[r - 1, c - 1] > 0),
// with the pixels' own depth and colour. So the frame read from a PCD is the object's
// bounding box without background, while the PNG crop has background and a margin. The
// object-only description removes both differences; what is left is the one-pixel shift
// of the silhouette, which bounds the tolerances below.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "app_runner.h"
#include "kdes/eval/batch_prediction.h"
#include "kdes/eval/pcd_frame.h"
#include "kdes/frames/object_only.h"
#include "kdes/frames/rgbd_frame.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/extractor.h"
#include "kdes/pipeline/recognizer.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using namespace kdes;
using kdes::test::RunResult;

namespace {

// |score(png) - score(pcd)| of the object-only model. Measured: ball 0.013, cap 0.225,
// cell_phone 0.357, cereal_box 0.271 (PNG scores 0.96-0.99, PCD scores 0.62-1.00). What is
// left is the mask's one-pixel shift (SOURCE.md): on a thin object such as the phone
// (44 px high) it moves a quarter of the eroded silhouette's pixels; per descriptor it
// shows most in spin and depth-lbp (the test below prints the table). The default
// model's gaps are 0.66-1.15 (kMinDefaultGap): PCD scores -0.18 to 0.31.
constexpr double kScoreTolerance = 0.4;
constexpr double kMinDefaultGap = 0.6;

const std::vector<std::string> kViews{"ball_1_1_1", "cap_1_1_1", "cell_phone_1_1_1", "cereal_box_1_1_1"};

fs::path pngDir(const std::string& view) {
  const frames::FrameId id = *frames::parseFrameId(view);
  return test::sharedData("rgbd-object-sample") / id.category / id.instanceName();
}
fs::path pcdPath(const std::string& view) {
  const frames::FrameId id = *frames::parseFrameId(view);
  return test::sharedData("rgbd-object-pcd-sample") / id.category / id.instanceName() / (view + ".pcd");
}
frames::RGBDFrame pngFrame(const std::string& view) {
  return frames::loadFrame(frames::FramePaths::forCrop(pngDir(view).string(), view));
}
frames::RGBDFrame pcdFrame(const std::string& view) {
  frames::RGBDFrame f = eval::loadPcdFrame(pcdPath(view).string(), "auto", geometry::Intrinsics());
  f.id = *frames::parseFrameId(view);
  return f;
}
// The PNG frame with its background missing (depth 0, colour black outside the object's
// pixels), crop and margin kept: isolates the background's share of the difference.
frames::RGBDFrame withoutBackground(const frames::RGBDFrame& f) {
  frames::RGBDFrame g = f;
  const cv::Mat object = (f.mask != 0) & (f.depth > 0);
  g.depth = cv::Mat(f.depth.size(), f.depth.type(), cv::Scalar(0));  // new buffers, f untouched
  f.depth.copyTo(g.depth, object);
  g.color = cv::Mat(f.color.size(), f.color.type(), cv::Scalar(0, 0, 0));
  f.color.copyTo(g.color, object);
  g.mask = object;
  return g;
}
double relativeDifference(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return static_cast<double>((a - b).norm() / std::max(a.norm(), 1e-12f));
}

// Both models are trained once for every test of this file.
class PcdObjectOnly : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(test::sharedData("rgbd-object-sample")) || !fs::exists(test::sharedData("rgbd-object-pcd-sample")))
      return;
    tmp_ = new test::TempDir("kdes_pcd_object_only");
    test::AppRunner run{tmp_->path()};
    const fs::path config = tmp_->path() / "config.json";
    std::ofstream(config) << R"({"codebook":{"words":64,"max_frames":0}})";
    for (const bool object_only : {false, true}) {
      const fs::path out = tmp_->path() / (object_only ? "object" : "whole");
      std::vector<std::string> a{test::sharedData("rgbd-object-sample").string(), "-o", out.string(),
                                 "--descriptors", "all", "--subsample", "40", "--config", config.string(),
                                 "--threads", "2"};
      if (object_only) a.push_back("--object-only");
      RunResult r = run("kdes_extract", a);
      if (r.exit_code != 0) {
        setup_error_ += "kdes_extract: " + r.output;
        return;
      }
      r = run("kdes_train", {out.string(), "--label", "category", "--save-model", (out / "model.h5").string()});
      if (r.exit_code != 0) {
        setup_error_ += "kdes_train: " + r.output;
        return;
      }
      (object_only ? object_model_ : whole_model_) = (out / "model.h5").string();
    }
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  void SetUp() override {
    KDES_REQUIRE_PATH(test::sharedData("rgbd-object-sample"));
    KDES_REQUIRE_PATH(test::sharedData("rgbd-object-pcd-sample"));
    ASSERT_TRUE(setup_error_.empty()) << setup_error_;
    ASSERT_FALSE(object_model_.empty());
  }

  // kdes_predict's path: the 4 PNG frames (named by their depth files) and the PCD folder.
  static std::map<std::string, std::pair<pipeline::Prediction, pipeline::Prediction>> predictBoth(
      const pipeline::Recognizer& rec) {
    std::vector<std::string> png;
    for (const auto& v : kViews) png.push_back((pngDir(v) / (v + "_depthcrop.png")).string());
    const auto a = eval::predictInputs(rec, eval::predictionInputs(png, rec, {}));
    const auto b = eval::predictInputs(
        rec, eval::predictionInputs({test::sharedData("rgbd-object-pcd-sample").string()}, rec, {}));
    std::map<std::string, std::pair<pipeline::Prediction, pipeline::Prediction>> out;
    for (const auto& o : a) {
      EXPECT_FALSE(o.failed) << o.name << ": " << o.error;
      out[o.name].first = o.prediction;
    }
    for (const auto& o : b) {
      EXPECT_FALSE(o.failed) << o.name << ": " << o.error;
      out[o.name].second = o.prediction;
    }
    EXPECT_EQ(out.size(), kViews.size());
    return out;
  }

  static test::TempDir* tmp_;
  static std::string whole_model_, object_model_, setup_error_;
};
test::TempDir* PcdObjectOnly::tmp_ = nullptr;
std::string PcdObjectOnly::whole_model_, PcdObjectOnly::object_model_, PcdObjectOnly::setup_error_;

}  // namespace

// Pixels: the object-only frames of a PNG crop and of its PCD have the same size and
// place within one pixel (the silhouette's shift) and the same depth and colour on every
// pixel both hold. Without erosion the PCD's silhouette holds background pixels (the
// shift's band on the bottom-right side); with the default erosion of one pixel every
// pixel it keeps is a pixel of the PNG's object (mask and depth).
// Needs no model: a plain test, so its process does not train the fixture's two models
// (every test is its own process under ctest).
TEST(PcdObjectOnlyFrames, ObjectOnlyFramesOfAPngCropAndItsCloudAgree) {
  KDES_REQUIRE_PATH(test::sharedData("rgbd-object-sample"));
  KDES_REQUIRE_PATH(test::sharedData("rgbd-object-pcd-sample"));
  const int erosion = pipeline::PipelineConfig().object_only.erosion;
  ASSERT_EQ(erosion, 1);
  for (const auto& v : kViews) {
    SCOPED_TRACE(v);
    const frames::RGBDFrame png = pngFrame(v), pcd = pcdFrame(v);
    // Read as it is, the PCD's frame is the object's box; the PNG crop is larger.
    EXPECT_LT(pcd.depth.total(), png.depth.total());
    const cv::Mat png_object = (png.mask != 0) & (png.depth > 0);
    for (const int e : {0, erosion}) {
      const frames::RGBDFrame a = frames::objectOnlyFrame(png, 8, e), b = frames::objectOnlyFrame(pcd, 8, e);
      EXPECT_LE(std::abs(a.width() - b.width()), 1);
      EXPECT_LE(std::abs(a.height() - b.height()), 1);
      const cv::Point shift = b.top_left - a.top_left;  // the mask's one-pixel shift: 0 or 1
      EXPECT_TRUE(shift.x >= 0 && shift.x <= 1 && shift.y >= 0 && shift.y <= 1) << shift;
      long both = 0, only_a = 0, depth_differs = 0, colour_differs = 0, background = 0;
      for (int r = 0; r < a.height(); ++r)
        for (int c = 0; c < a.width(); ++c) {
          const int rb = r - shift.y, cb = c - shift.x;  // the same full-frame pixel in b
          const bool in_b = rb >= 0 && cb >= 0 && rb < b.height() && cb < b.width() && b.mask.at<uchar>(rb, cb);
          const bool in_a = a.mask.at<uchar>(r, c) != 0;
          if (in_a && in_b) {
            ++both;
            depth_differs += a.depth.at<std::uint16_t>(r, c) != b.depth.at<std::uint16_t>(rb, cb);
            colour_differs += a.color.at<cv::Vec3b>(r, c) != b.color.at<cv::Vec3b>(rb, cb);
          }
          only_a += in_a && !in_b;
        }
      for (int r = 0; r < b.height(); ++r)
        for (int c = 0; c < b.width(); ++c) {
          if (!b.mask.at<uchar>(r, c)) continue;
          const cv::Point p = b.top_left + cv::Point(c, r) - png.top_left;  // in the PNG crop
          background += p.x < 0 || p.y < 0 || p.x >= png.width() || p.y >= png.height() ||
                        !png_object.at<uchar>(p.y, p.x);
        }
      const long only_b = cv::countNonZero(b.mask) - both;
      std::cout << v << " (erosion " << e << "): png crop " << png.width() << "x" << png.height() << ", pcd "
                << pcd.width() << "x" << pcd.height() << ", object-only " << a.width() << "x" << a.height() << " / "
                << b.width() << "x" << b.height() << ", pixels in both " << both << ", png only " << only_a
                << ", pcd only " << only_b << ", pcd pixels outside the png's object " << background << "\n";
      EXPECT_EQ(depth_differs, 0);
      EXPECT_EQ(colour_differs, 0);
      // SOURCE.md: 0.4-9.6 % of a PCD's points lie outside the unshifted mask.
      // (0.23 of the eroded phone, 44 px high)
      EXPECT_LE(only_a + only_b, 0.25 * static_cast<double>(both));
      if (e == 0) {
        EXPECT_GT(background, 0);  // the quirk: background pixels in the PCD's silhouette
      } else {
        EXPECT_EQ(background, 0);
      }
      if (e == 0) {  // without erosion, applying it twice changes nothing
        const frames::RGBDFrame aa = frames::objectOnlyFrame(a, 8, 0);
        EXPECT_EQ(aa.top_left, a.top_left);
        ASSERT_EQ(aa.depth.size(), a.depth.size());
        EXPECT_EQ(cv::norm(aa.depth, a.depth, cv::NORM_INF), 0.0);
      }
    }
  }
}

// Per descriptor: how far the pooled features of a PCD are from those of its PNG frame
// (||x_png - x_pcd|| / ||x_png||, mean over the 4 views), and which part of the default
// model's gap the missing background makes (PNG vs the PNG without background, same crop)
// and which the crop's extent and the quirk (the PNG without background vs the PCD). The
// object-only model's gap is the one-pixel shift of the silhouette only.
TEST_F(PcdObjectOnly, PooledFeaturesOfAPngCropAndItsCloudAgreeObjectOnly) {
  const pipeline::Recognizer whole = pipeline::Recognizer::load(whole_model_);
  const pipeline::Recognizer object = pipeline::Recognizer::load(object_model_);
  // One extractor per descriptor, so a descriptor that cannot describe a frame (the
  // covariance of a PNG without background) leaves the others measured.
  auto features = [](const pipeline::Recognizer& rec, pipeline::DescriptorType t, const frames::RGBDFrame& f) {
    pipeline::Codebooks books;
    if (rec.extractor().codebooks().count(t)) books.emplace(t, rec.extractor().codebooks().at(t));
    try {
      return pipeline::FeatureExtractor(rec.config(), {t}, books)(f).at(pipeline::descriptorName(t));
    } catch (const std::exception& e) {
      std::cout << "  (" << pipeline::descriptorName(t) << ": " << e.what() << ")\n";
      return Eigen::VectorXf();
    }
  };
  auto gap = [](const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
    return a.size() && b.size() ? relativeDifference(a, b) : std::nan("");
  };
  std::cout << std::fixed << std::setprecision(3)
            << "mean relative difference over the 4 views: default png-pcd (png-png without background, "
               "png without background-pcd); object-only png-pcd\n";
  for (pipeline::DescriptorType t : whole.types()) {
    const std::string name = pipeline::descriptorName(t);
    double total = 0, background = 0, extent = 0, object_gap = 0;
    for (const auto& v : kViews) {
      SCOPED_TRACE(name + " " + v);
      const frames::RGBDFrame png = pngFrame(v), pcd = pcdFrame(v);
      const Eigen::VectorXf wp = features(whole, t, png), wb = features(whole, t, withoutBackground(png)),
                            wc = features(whole, t, pcd), op = features(object, t, png), oc = features(object, t, pcd);
      ASSERT_GT(wp.size(), 0);
      ASSERT_GT(wc.size(), 0);
      ASSERT_GT(op.size(), 0);
      ASSERT_GT(oc.size(), 0);
      const double g = gap(wp, wc), o = gap(op, oc);
      EXPECT_LT(o, g);  // object only is closer, on every view and descriptor
      total += g / 4, object_gap += o / 4, background += gap(wp, wb) / 4, extent += gap(wb, wc) / 4;
    }
    std::cout << "  " << std::setw(16) << name << "  " << total << " (" << background << ", " << extent
              << "); object-only " << object_gap << "\n";
  }
}

// Scores: the object-only model gives the PCDs the labels of their PNG frames and scores
// within kScoreTolerance; the default model's gap is recorded below.
TEST_F(PcdObjectOnly, ObjectOnlyModelScoresPcdsLikeTheirPngFrames) {
  const pipeline::Recognizer object = pipeline::Recognizer::load(object_model_);
  const pipeline::Recognizer whole = pipeline::Recognizer::load(whole_model_);
  std::cout << std::fixed << std::setprecision(4);
  for (const auto& [name, p] : predictBoth(whole)) {
    std::cout << "default     " << name << ": png " << p.first.label << " " << p.first.score << ", pcd "
              << p.second.label << " " << p.second.score << "\n";
    EXPECT_GT(p.first.score - p.second.score, kMinDefaultGap) << name;  // the gap the option closes
  }
  for (const auto& [name, p] : predictBoth(object)) {
    std::cout << "object-only " << name << ": png " << p.first.label << " " << p.first.score << ", pcd "
              << p.second.label << " " << p.second.score << "\n";
    EXPECT_EQ(p.first.label, p.second.label) << name;
    EXPECT_NEAR(p.first.score, p.second.score, kScoreTolerance) << name;
  }
}

// The option is recorded in the store's and the model's configuration (absent from the
// default's, whose bytes are those of a model made before the option); kdes_predict on
// .pcd input with the default model says its scores are not comparable, and how to train
// an object-only model; with the object-only model it says nothing.
TEST_F(PcdObjectOnly, OptionIsRecordedAndPredictSaysWhenScoresAreNotComparable) {
  const pipeline::Recognizer object = pipeline::Recognizer::load(object_model_);
  const pipeline::Recognizer whole = pipeline::Recognizer::load(whole_model_);
  EXPECT_TRUE(object.config().object_only.enabled);
  EXPECT_FALSE(whole.config().object_only.enabled);
  EXPECT_TRUE(pipeline::toJson(object.config()).contains("object_only"));
  EXPECT_FALSE(pipeline::toJson(whole.config()).contains("object_only"));

  test::AppRunner run{tmp_->path()};
  const std::string pcds = test::sharedData("rgbd-object-pcd-sample").string();
  RunResult r = run("kdes_predict", {"--model", whole_model_, pcds});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("notice"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not comparable"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--object-only"), std::string::npos) << r.output;
  r = run("kdes_predict", {"--model", object_model_, pcds});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("notice"), std::string::npos) << r.output;
  // PNG input with the default model: no notice either.
  r = run("kdes_predict", {"--model", whole_model_, (pngDir("ball_1_1_1") / "ball_1_1_1_depthcrop.png").string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("notice"), std::string::npos) << r.output;
}
