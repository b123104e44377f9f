// eval::selectFrames / whyNoFrames (the tools' frame selection) and eval::spreadOf on
// data/synthetic: what an empty selection says, filter by filter.
#include <gtest/gtest.h>

#include "kdes/eval/frame_selection.h"
#include "kdes/eval/frame_statistics.h"
#include "test_utils.h"

namespace {

std::string data() { return (kdes::test::sourceDir() / "data" / "synthetic").string(); }

std::string whyNot(const kdes::frames::DatasetFilter& f) {
  try {
    kdes::eval::selectFrames(data(), f);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(FrameSelection, SelectsTheFilteredFramesOrSaysWhichFilterMatchedNothing) {
  kdes::frames::DatasetFilter f;
  f.instances = {"box_1"};
  const kdes::frames::Dataset ds = kdes::eval::selectFrames(data(), f);
  ASSERT_GT(ds.size(), 0u);
  for (const auto& e : ds.entries()) EXPECT_EQ(e.id.instanceName(), "box_1");
  EXPECT_TRUE(kdes::eval::restrictsFrames(f));

  const std::string why = whyNot({{}, {"box_9"}, {}, 1});
  EXPECT_NE(why.find("no frame matches --instance box_9"), std::string::npos) << why;
  EXPECT_NE(why.find("frames in the folder)"), std::string::npos) << why;
  kdes::frames::DatasetFilter both;
  both.categories = {"box"};
  both.instances = {"mug_1"};
  EXPECT_NE(whyNot(both).find("no frame matches the filters together"), std::string::npos)
      << whyNot(both);
  kdes::frames::DatasetFilter video;
  video.videos = {7};
  EXPECT_NE(whyNot(video).find("no frame matches --video 7"), std::string::npos) << whyNot(video);

  kdes::frames::DatasetFilter sub;
  sub.subsample = 3;
  EXPECT_FALSE(kdes::eval::restrictsFrames(sub));  // only thins, never empties a video
}

TEST(FrameStatistics, SpreadIsMinUpperMedianMax) {
  const auto s = kdes::eval::spreadOf({0.4, 0.1, 0.3, 0.2});
  EXPECT_EQ(s.min, 0.1);
  EXPECT_EQ(s.median, 0.3);
  EXPECT_EQ(s.max, 0.4);
  EXPECT_THROW(kdes::eval::spreadOf({}), std::invalid_argument);
}

}  // namespace
