#include <gtest/gtest.h>

#include <set>

#include "kdes/eval/protocols.h"

using namespace kdes::eval;
using kdes::frames::FrameId;

namespace {

// cats x instances x videos {1,2,4} x frames
std::vector<FrameId> grid(const std::vector<std::pair<std::string, int>>& cats, int frames = 9) {
  std::vector<FrameId> out;
  for (const auto& [c, n] : cats)
    for (int i = 1; i <= n; ++i)
      for (int v : {1, 2, 4})
        for (int f = 1; f <= frames; ++f) out.push_back({c, i, v, f});
  return out;
}

std::set<std::string> instancesOf(const std::vector<FrameId>& f, const std::vector<int>& idx) {
  std::set<std::string> s;
  for (int i : idx) s.insert(f[i].instanceName());
  return s;
}

}  // namespace

TEST(Protocols, InstanceLeaveSequenceOutTrainsOnVideos1And4) {
  const auto f = grid({{"apple", 2}, {"ball", 1}});
  const auto splits = makeSplits(f, Protocol::InstanceLSO);
  ASSERT_EQ(splits.size(), 1u);
  for (int i : splits[0].train) EXPECT_NE(f[i].video, 2);
  for (int i : splits[0].test) EXPECT_EQ(f[i].video, 2);
  EXPECT_EQ(splits[0].train.size() + splits[0].test.size(), f.size());
  EXPECT_EQ(splits[0].test.size(), f.size() / 3);
}

TEST(Protocols, InstanceLeaveSequenceOutNeedsVideo2) {
  std::vector<FrameId> f{{"apple", 1, 1, 1}, {"apple", 1, 4, 1}};
  EXPECT_THROW(makeSplits(f, Protocol::InstanceLSO), std::invalid_argument);
}

TEST(Protocols, AlternatingContiguousFramesUsesSevenOfNineSequences) {
  const auto f = grid({{"apple", 2}}, 12);
  ProtocolOptions o;
  o.trials = 4;
  o.seed = 7;
  const auto splits = makeSplits(f, Protocol::InstanceACF, o);
  ASSERT_EQ(splits.size(), 4u);
  for (const auto& s : splits) {
    // 2 instances x 2 test sequences x 4 frames (a third of 12).
    EXPECT_EQ(s.test.size(), 2u * 2u * 4u);
    EXPECT_EQ(s.train.size() + s.test.size(), f.size());
    // Test sequences are contiguous thirds: frames 1-4, 5-8 or 9-12 of one video.
    std::set<std::string> seq;
    for (int i : s.test) seq.insert(f[i].instanceName() + "_" + std::to_string(f[i].video) + "_" + std::to_string((f[i].frame - 1) / 4));
    EXPECT_EQ(seq.size(), 4u);
  }
  EXPECT_NE(splits[0].test, splits[1].test);  // trials differ
  EXPECT_EQ(makeSplits(f, Protocol::InstanceACF, o)[2].test, splits[2].test);  // and are reproducible
}

TEST(Protocols, CategoryHoldsOutOneInstancePerCategory) {
  const auto f = grid({{"apple", 3}, {"ball", 2}, {"cap", 1}}, 2);
  ProtocolOptions o;
  o.trials = 6;
  const auto splits = makeSplits(f, Protocol::Category, o);
  ASSERT_EQ(splits.size(), 6u);
  std::set<std::string> held_out_apples;
  for (const auto& s : splits) {
    const auto test_inst = instancesOf(f, s.test), train_inst = instancesOf(f, s.train);
    EXPECT_EQ(test_inst.size(), 2u);  // one apple, one ball; cap excluded
    for (const auto& t : test_inst) EXPECT_FALSE(train_inst.count(t));
    EXPECT_FALSE(train_inst.count("cap_1"));
    for (const auto& t : test_inst)
      if (t.rfind("apple", 0) == 0) held_out_apples.insert(t);
  }
  EXPECT_GE(held_out_apples.size(), 2u);  // random over trials
  ASSERT_EQ(splits[0].excluded.size(), 1u);
  EXPECT_NE(splits[0].excluded[0].find("cap"), std::string::npos);
}

TEST(Protocols, CategoryNeedsTwoCategoriesWithTwoInstances) {
  EXPECT_THROW(makeSplits(grid({{"apple", 3}, {"cap", 1}}), Protocol::Category), std::invalid_argument);
}

TEST(Protocols, CategorySubsampledCoversEveryN) {
  const auto f = grid({{"a", 2}, {"b", 2}, {"c", 2}, {"d", 3}}, 1);
  ProtocolOptions o;
  o.trials = 3;
  const auto splits = makeSplits(f, Protocol::CategorySubsampled, o);
  EXPECT_EQ(splits.size(), 3u * 3u);  // n = 2, 3, 4
  for (const auto& s : splits) {
    std::set<std::string> cats;
    for (int i : s.train) cats.insert(f[i].category);
    for (int i : s.test) cats.insert(f[i].category);
    EXPECT_EQ(static_cast<int>(cats.size()), s.num_categories);
    EXPECT_EQ(static_cast<int>(instancesOf(f, s.test).size()), s.num_categories);
  }
}

TEST(Protocols, ParsesNamesAndRejectsUnknownOnes) {
  EXPECT_EQ(parseProtocol("instance-acf"), Protocol::InstanceACF);
  EXPECT_EQ(protocolName(parseProtocol("category-subsampled")), "category-subsampled");
  EXPECT_THROW(parseProtocol("leave-one-out"), std::invalid_argument);
  EXPECT_EQ(labelOf(FrameId{"coffee_mug", 2, 1, 1}, LabelKind::Instance), "coffee_mug_2");
  EXPECT_EQ(labelOf(FrameId{"coffee_mug", 2, 1, 1}, LabelKind::Category), "coffee_mug");
}
