#include <gtest/gtest.h>

#include "kdes/frames/dataset.h"
#include "kdes/frames/frame_id.h"

using kdes::frames::FrameFileKind;
using kdes::frames::parseFrameId;

TEST(FrameId, ParsesFromTheRightSoCategoriesMayHoldUnderscores) {
  const auto id = parseFrameId("coffee_mug_1_2_33");
  ASSERT_TRUE(id);
  EXPECT_EQ(id->category, "coffee_mug");
  EXPECT_EQ(id->instance, 1);
  EXPECT_EQ(id->video, 2);
  EXPECT_EQ(id->frame, 33);
  EXPECT_EQ(id->name(), "coffee_mug_1_2_33");
  EXPECT_EQ(id->instanceName(), "coffee_mug_1");
  const auto deep = parseFrameId("a_b_c_d_10_4_208");
  ASSERT_TRUE(deep);
  EXPECT_EQ(deep->category, "a_b_c_d");
  EXPECT_EQ(deep->instance, 10);
}

TEST(FrameId, RejectsNamesThatDoNotParse) {
  for (const char* bad : {"", "apple", "apple_1", "apple_1_2", "_1_2_3", "1_2_3", "apple_x_1_2", "apple_1_2_",
                          "apple_1_2_3a", "apple__1_2_3", "apple_-1_2_3", "apple_1_2_99999999999"})
    EXPECT_FALSE(parseFrameId(bad)) << bad;
  // A numeric category is allowed as long as something precedes the three numbers.
  EXPECT_TRUE(parseFrameId("7up_1_2_3"));
}

TEST(FrameId, SplitsEveryKnownSuffix) {
  std::string stem;
  FrameFileKind kind;
  bool full = false;
  ASSERT_TRUE(kdes::frames::splitFrameFileName("apple_1_1_1_depthcrop.png", stem, kind, full));
  EXPECT_EQ(stem, "apple_1_1_1");
  EXPECT_EQ(kind, FrameFileKind::Depth);
  EXPECT_FALSE(full);
  ASSERT_TRUE(kdes::frames::splitFrameFileName("apple_1_1_1_crop.png", stem, kind, full));
  EXPECT_EQ(kind, FrameFileKind::Color);
  ASSERT_TRUE(kdes::frames::splitFrameFileName("apple_1_1_1_maskcrop.png", stem, kind, full));
  EXPECT_EQ(kind, FrameFileKind::Mask);
  ASSERT_TRUE(kdes::frames::splitFrameFileName("apple_1_1_1_loc.txt", stem, kind, full));
  EXPECT_EQ(kind, FrameFileKind::Location);
  ASSERT_TRUE(kdes::frames::splitFrameFileName("apple_1_1_1_depth.png", stem, kind, full));
  EXPECT_EQ(kind, FrameFileKind::Depth);
  EXPECT_TRUE(full);
  ASSERT_TRUE(kdes::frames::splitFrameFileName("apple_1_1_1.png", stem, kind, full));
  EXPECT_EQ(kind, FrameFileKind::Color);
  EXPECT_EQ(stem, "apple_1_1_1");
  EXPECT_FALSE(kdes::frames::splitFrameFileName("SOURCE.md", stem, kind, full));
  EXPECT_FALSE(kdes::frames::splitFrameFileName("_crop.png", stem, kind, full));
}

TEST(NaturalSort, DigitRunsCompareByValue) {
  using kdes::frames::naturalLess;
  EXPECT_TRUE(naturalLess("apple_2", "apple_10"));
  EXPECT_FALSE(naturalLess("apple_10", "apple_2"));
  EXPECT_TRUE(naturalLess("frame9", "frame10"));
  EXPECT_TRUE(naturalLess("a", "b"));
  EXPECT_TRUE(naturalLess("apple", "apple_1"));
  EXPECT_FALSE(naturalLess("x1", "x1"));
  EXPECT_TRUE(naturalLess("x01", "x2"));
  std::vector<std::string> v{"ball_10", "ball_9", "apple_1", "ball_1"};
  std::sort(v.begin(), v.end(), naturalLess);
  EXPECT_EQ(v, (std::vector<std::string>{"apple_1", "ball_1", "ball_9", "ball_10"}));
}

TEST(FrameId, OrdersNaturally) {
  const auto a = *parseFrameId("apple_1_1_9"), b = *parseFrameId("apple_1_1_10"), c = *parseFrameId("apple_2_1_1");
  EXPECT_TRUE(a < b);
  EXPECT_TRUE(b < c);
  EXPECT_FALSE(b < a);
}
