// frames::objectOnlyFrame: the object's pixels (mask and depth) only, in a crop of their
// bounding box plus the margin, placed where they were in the full frame.
#include <gtest/gtest.h>

#include "kdes/frames/object_only.h"

using kdes::frames::objectOnlyFrame;
using kdes::frames::RGBDFrame;

namespace {

// A 12 x 10 crop at (100, 50): background depth 2000 mm and grey colour everywhere; the
// object (mask) is the box rows 3..6, columns 4..8 at 800 mm with a distinct colour per
// pixel, and one of its pixels (row 3, column 4) has no depth reading.
RGBDFrame makeFrame() {
  RGBDFrame f;
  f.depth = cv::Mat(10, 12, CV_16UC1, cv::Scalar(2000));
  f.color = cv::Mat(10, 12, CV_8UC3, cv::Scalar(90, 90, 90));
  f.mask = cv::Mat(10, 12, CV_8UC1, cv::Scalar(0));
  for (int r = 3; r <= 6; ++r)
    for (int c = 4; c <= 8; ++c) {
      f.mask.at<uchar>(r, c) = 255;
      f.depth.at<std::uint16_t>(r, c) = 800;
      f.color.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(r), static_cast<uchar>(c), 200);
    }
  f.depth.at<std::uint16_t>(3, 4) = 0;
  f.top_left = cv::Point(100, 50);
  f.has_location = true;
  return f;
}

}  // namespace

TEST(ObjectOnlyFrame, KeepsTheObjectInItsBoxPlusMargin) {
  const RGBDFrame f = makeFrame();
  const RGBDFrame o = objectOnlyFrame(f, 2);
  // Box: rows 3..6, columns 4..8 (the pixel without depth is a corner, the box keeps its
  // row and column through the others), plus 2 on every side.
  EXPECT_EQ(o.width(), 5 + 4);
  EXPECT_EQ(o.height(), 4 + 4);
  EXPECT_EQ(o.top_left, cv::Point(100 + 4 - 2, 50 + 3 - 2));
  EXPECT_TRUE(o.has_location);
  int object = 0;
  for (int r = 0; r < o.height(); ++r)
    for (int c = 0; c < o.width(); ++c) {
      const int fr = r + 3 - 2, fc = c + 4 - 2;  // the same pixel in f (may be outside it)
      const bool inside = fr >= 3 && fr <= 6 && fc >= 4 && fc <= 8 && !(fr == 3 && fc == 4);
      if (inside) {
        ++object;
        EXPECT_EQ(o.depth.at<std::uint16_t>(r, c), 800);
        EXPECT_EQ(o.color.at<cv::Vec3b>(r, c), f.color.at<cv::Vec3b>(fr, fc));
        EXPECT_EQ(o.mask.at<uchar>(r, c), 255);
      } else {  // background and the pixel without depth: missing
        EXPECT_EQ(o.depth.at<std::uint16_t>(r, c), 0) << r << "," << c;
        EXPECT_EQ(o.color.at<cv::Vec3b>(r, c), cv::Vec3b(0, 0, 0)) << r << "," << c;
        EXPECT_EQ(o.mask.at<uchar>(r, c), 0) << r << "," << c;
      }
    }
  EXPECT_EQ(object, 19);
}

TEST(ObjectOnlyFrame, PadsBeyondTheCropAndIsIdempotent) {
  RGBDFrame f = makeFrame();
  f.mask.setTo(255);  // the whole crop is the object: the margin lies outside it
  const RGBDFrame o = objectOnlyFrame(f, 3);
  EXPECT_EQ(o.width(), 12 + 6);
  EXPECT_EQ(o.height(), 10 + 6);
  EXPECT_EQ(o.top_left, cv::Point(97, 47));
  EXPECT_EQ(o.depth.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(o.depth.at<std::uint16_t>(3, 3), 2000);
  const RGBDFrame again = objectOnlyFrame(o, 3);
  EXPECT_EQ(again.top_left, o.top_left);
  EXPECT_EQ(again.depth.size(), o.depth.size());
  EXPECT_EQ(cv::norm(again.depth, o.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(again.color, o.color, cv::NORM_INF), 0.0);
}

// Erosion by one pixel (3 x 3 square, beyond the crop missing) keeps the object's pixels
// whose 8 neighbours are all object pixels: rows 4..5, columns 5..7 less the neighbours
// of the pixel without depth (row 4, column 5). The crop stays the un-eroded box's.
TEST(ObjectOnlyFrame, ErosionRemovesTheSilhouettesBoundary) {
  const RGBDFrame o = objectOnlyFrame(makeFrame(), 1, 1);
  EXPECT_EQ(cv::countNonZero(o.mask), 5);
  EXPECT_EQ(o.width(), 5 + 2);
  EXPECT_EQ(o.height(), 4 + 2);
  EXPECT_EQ(o.top_left, cv::Point(100 + 4 - 1, 50 + 3 - 1));
  EXPECT_EQ(o.mask.at<uchar>(2, 2), 0);  // (4, 5): next to the pixel without depth
  EXPECT_EQ(o.depth.at<std::uint16_t>(2, 2), 0);
  EXPECT_EQ(o.depth.at<std::uint16_t>(2, 3), 800);  // (4, 6)
  EXPECT_EQ(o.mask.at<uchar>(1, 3), 0);  // (3, 6): the boundary row
  // The whole crop as the object: its edge rows and columns go (the crop's outside is missing).
  RGBDFrame f = makeFrame();
  f.mask.setTo(255);
  f.depth.setTo(1000);
  EXPECT_EQ(cv::countNonZero(objectOnlyFrame(f, 0, 1).mask), (12 - 2) * (10 - 2));
  EXPECT_THROW(objectOnlyFrame(f, 0, -1), std::invalid_argument);
  EXPECT_THROW(objectOnlyFrame(makeFrame(), 0, 3), kdes::frames::FrameError);  // nothing left
}

TEST(ObjectOnlyFrame, DepthOnlyFramesAndErrors) {
  RGBDFrame f = makeFrame();
  f.color = cv::Mat();
  EXPECT_TRUE(objectOnlyFrame(f, 0).color.empty());
  EXPECT_EQ(objectOnlyFrame(f, 0).width(), 5);
  EXPECT_THROW(objectOnlyFrame(f, -1), std::invalid_argument);
  f.mask.setTo(0);
  EXPECT_THROW(objectOnlyFrame(f, 0), kdes::frames::FrameError);
  f.mask = cv::Mat(3, 3, CV_8UC1, cv::Scalar(255));
  EXPECT_THROW(objectOnlyFrame(f, 0), std::invalid_argument);
}
