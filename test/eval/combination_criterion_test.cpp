// The training-only criterion of the default combination (eval/combination_criterion.h):
// the rule, the four candidates, that the criterion never reads a frame outside the
// training frames it is given, and synthetic stores whose winner is known.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <iostream>
#include <random>

#include "kdes/eval/combination_criterion.h"
#include "kdes/eval/store_training.h"
#include "kdes/pipeline/config.h"

using namespace kdes;

namespace {

// `categories` categories of `instances` instances, 2 frames each, video 1. Block "spin"
// (dim 6) carries the category with the given separation plus a per-instance offset; block
// "size" (dim `noise_dim`) carries it with `size_separation` (0: pure noise).
pipeline::FeatureStore makeStore(int categories, int instances, double separation, double size_separation,
                                 int noise_dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  pipeline::FeatureStore s;
  const int n = categories * instances * 2;
  Eigen::MatrixXf spin(6, n), size(noise_dim, n);
  int j = 0;
  for (int c = 0; c < categories; ++c)
    for (int i = 1; i <= instances; ++i) {
      Eigen::VectorXf offset(6);
      for (int r = 0; r < 6; ++r) offset(r) = 0.3f * uni(rng);
      for (int f = 1; f <= 2; ++f, ++j) {
        for (int r = 0; r < 6; ++r)
          spin(r, j) = static_cast<float>(r % categories == c ? separation : 0.0) + offset(r) + 0.2f * uni(rng);
        for (int r = 0; r < noise_dim; ++r)
          size(r, j) = static_cast<float>(r % categories == c ? size_separation : 0.0) + uni(rng) - 0.5f;
        s.frames.push_back({"cat" + std::to_string(c + 1), i, 1, f});
      }
    }
  s.features["spin"] = spin;
  s.features["size"] = size;
  return s;
}

std::vector<int> allFrames(const pipeline::FeatureStore& s) {
  std::vector<int> v(s.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<int>(i);
  return v;
}

}  // namespace

TEST(CombinationRule, AMoreComplexCandidateMustBeatTheCurrentChoiceByTheMargin) {
  EXPECT_EQ(eval::chooseByRule({0.60, 0.603, 0.61, 0.612}, 0.005), 2u);  // (2) +0.3, (3) +1.0, (4) +0.2 over (3)
  EXPECT_EQ(eval::chooseByRule({0.60, 0.605, 0.605, 0.605}, 0.005), 0u);  // exactly the margin is not enough
  EXPECT_EQ(eval::chooseByRule({0.60, 0.59, 0.70, 0.80}, 0.005), 3u);
  EXPECT_EQ(eval::chooseByRule({0.70, 0.80, 0.71, 0.72}, 0.005), 1u);  // later ones are measured against (2)
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(eval::chooseByRule({0.60, nan, 0.70, nan}, 0.005), 2u);
  EXPECT_EQ(eval::chooseByRule({nan, 0.5}, 0.005), 1u);
}

TEST(CombinationCandidates, AreTheFourOfTheRuleSimplestFirst) {
  pipeline::ClassifierParams base;
  base.power = 0.5;
  base.block_weights = {{"spin", 2.0}};
  const auto c = eval::combinationCandidates(base);
  ASSERT_EQ(c.size(), 4u);
  for (const auto& k : c) {
    EXPECT_EQ(k.params.power, 0.5);
    EXPECT_TRUE(k.params.block_weights.empty());
  }
  EXPECT_EQ(c[0].params.combination, "concatenation");
  EXPECT_FALSE(c[0].params.auto_block_weights);
  EXPECT_EQ(c[1].params.combination, "late-fusion");
  EXPECT_EQ(c[1].params.fusion_weight_grid, std::vector<double>{1});
  EXPECT_EQ(c[2].params.combination, "concatenation");
  EXPECT_TRUE(c[2].params.auto_block_weights);
  EXPECT_EQ(c[3].params.combination, "late-fusion");
  EXPECT_EQ(c[3].params.fusion_weight_grid, (std::vector<double>{0, 0.5, 1, 2}));
}

TEST(CombinationCriterion, NeverReadsAFrameOutsideTheTrainingFrames) {
  pipeline::FeatureStore s = makeStore(3, 6, 1.0, 0.0, 6, 7);
  std::vector<int> train;  // instances 1-4 of each category; 5 and 6 play the test split
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.frames[i].instance <= 4) train.push_back(static_cast<int>(i));
  for (const auto& cand : eval::combinationCandidates({})) {
    const double a = eval::outOfFoldAccuracy(s, train, {"spin", "size"}, eval::LabelKind::Category, cand.params);
    pipeline::FeatureStore poisoned = s;
    for (auto& [name, m] : poisoned.features)
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s.frames[i].instance > 4) m.col(static_cast<Eigen::Index>(i)).setConstant(1e6f);
    EXPECT_EQ(eval::outOfFoldAccuracy(poisoned, train, {"spin", "size"}, eval::LabelKind::Category, cand.params), a)
        << cand.name;
    EXPECT_GT(a, 0.5) << cand.name;  // the spin block separates the categories
  }
}

TEST(CombinationCriterion, EquallyGoodCandidatesKeepTheSimplest) {
  // Both blocks separate the categories cleanly: every candidate is (near) perfect.
  const pipeline::FeatureStore s = makeStore(3, 6, 1.5, 1.5, 12, 3);
  eval::Split split;
  split.name = "all";
  split.train = allFrames(s);
  const auto r = eval::combinationCriterion(s, {"spin", "size"}, {split}, eval::LabelKind::Category,
                                            eval::combinationCandidates({}));
  ASSERT_EQ(r.summary.size(), 4u);
  for (const auto& m : r.summary) EXPECT_GE(m.mean, 0.95);
  EXPECT_EQ(r.winner, 0u);
  const std::string t = eval::criterionTable(r, 0.005);
  EXPECT_NE(t.find("(1) concatenation, equal l2 blocks"), std::string::npos);
  EXPECT_NE(t.find("<- chosen"), std::string::npos);
}

TEST(CombinationCriterion, AWideNoiseBlockIsDownWeighted) {
  // "spin" separates the categories, "size" is wide noise: with equal l2 blocks the noise
  // takes half the kernel; weights chosen inside the training folds shrink it, and the
  // rule moves off the equal concatenation; late fusion by cv drops it (weight 0) and wins.
  const pipeline::FeatureStore s = makeStore(3, 6, 0.35, 0.0, 400, 11);
  eval::Split split;
  split.name = "all";
  split.train = allFrames(s);
  const auto r = eval::combinationCriterion(s, {"spin", "size"}, {split}, eval::LabelKind::Category,
                                            eval::combinationCandidates({}));
  std::cout << eval::criterionTable(r, 0.005);
  EXPECT_NE(r.winner, 0u);
  EXPECT_EQ(r.winner, 3u);  // late fusion with weights by cv gives the noise block weight 0
  EXPECT_GT(r.summary[r.winner].mean, r.summary[0].mean + 0.005);
  EXPECT_GT(r.summary[2].mean, r.summary[0].mean) << eval::criterionTable(r, 0.005);
}

TEST(CombinationCriterion, RejectsASingleDescriptor) {
  const pipeline::FeatureStore s = makeStore(3, 3, 1.0, 0.0, 4, 1);
  eval::Split split;
  split.train = allFrames(s);
  EXPECT_THROW(eval::combinationCriterion(s, {"spin"}, {split}, eval::LabelKind::Category, eval::combinationCandidates({})),
               std::invalid_argument);
}

TEST(FusionWeightGrid, KdesTrainsOptionGivesTheLateFusionCandidates) {
  pipeline::FeatureStore s = makeStore(3, 3, 1.0, 0.0, 4, 1);
  s.config["config"] = pipeline::toJson(pipeline::PipelineConfig{});
  eval::StoreTrainingOptions o;
  o.protocol = "category";
  EXPECT_EQ(eval::storeTraining(s, "f.h5", o).classifier.fusion_weight_grid, (std::vector<double>{0, 0.5, 1, 2}));
  o.fusion_weight_grid = "1";  // candidate (2): equal weights
  EXPECT_EQ(eval::storeTraining(s, "f.h5", o).classifier.fusion_weight_grid, std::vector<double>{1});
  for (const char* bad : {"0", "0,-1", "1,x", ""})
    if (*bad) {
      o.fusion_weight_grid = bad;
      EXPECT_THROW(eval::storeTraining(s, "f.h5", o), eval::OptionError) << bad;
    }
}
