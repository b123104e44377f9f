// kdes_train --only-trial I + --merge-trials: evaluating each split of a protocol alone and
// merging the per-trial metrics JSONs gives exactly the JSON and the Markdown report of
// one run over every split (all numbers, the summed confusion matrices, mean +- sd, the
// category-subsampled curve, block weights, training cv), and bad sets of trials are
// refused with the reason.
#include <gtest/gtest.h>

#include <random>

#include "kdes/eval/evaluation.h"
#include "kdes/eval/trial_merge.h"
#include "test_utils.h"

using namespace kdes;
using namespace kdes::eval;

namespace {

// 4 categories x 3 instances x videos {1,2,4} x 4 frames; "spin" separates the
// categories (noisily: the accuracies differ between trials), "size" is noise. Two
// failed frames, for the record.
pipeline::FeatureStore makeStore() {
  pipeline::FeatureStore s;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  const std::vector<std::string> cats{"apple", "ball", "cup", "drum"};
  for (std::size_t c = 0; c < cats.size(); ++c)
    for (int i = 1; i <= 3; ++i)
      for (int v : {1, 2, 4})
        for (int f = 1; f <= 4; ++f) {
          Eigen::VectorXf spin(8), size(12);
          for (int r = 0; r < 8; ++r) spin(r) = (r % 4 == static_cast<int>(c) ? 0.35f : 0.f) + uni(rng);
          for (int r = 0; r < 12; ++r) size(r) = uni(rng);
          s.add(frames::FrameId{cats[c], i, v, f}, {{"spin", spin}, {"size", size}});
        }
  s.addFailure("apple_1_1_9", "apple_1_1_9_depthcrop.png: truncated");
  s.addFailure("cup_2_4_7", "cup_2_4_7_depthcrop.png: no depth");
  return s;
}

EvaluationOptions options(const std::string& protocol, int trials) {
  EvaluationOptions o;
  o.protocol = protocol;
  o.splits.trials = trials;
  o.splits.seed = 3;
  o.combine = true;
  o.train_cv = true;
  o.classifier.seed = 3;
  o.classifier.auto_block_weights = true;
  return o;
}

nlohmann::json withoutSeconds(nlohmann::json j) {
  j.erase("seconds");
  return j;
}

// Every split alone, through its JSON (what the trial tasks write and --merge-trials reads).
std::vector<EvaluationReport> trialsThroughJson(const pipeline::FeatureStore& store, EvaluationOptions o, int n) {
  std::vector<EvaluationReport> out;
  for (int i = n; i >= 1; --i) {  // any order
    o.only_split = i;
    const EvaluationReport t = evaluate(store, o);
    EXPECT_EQ(t.splits.size(), 1u);
    EXPECT_EQ(t.split_count, n);
    out.push_back(reportFromJson(nlohmann::json::parse(toJson(t).dump(2))));
  }
  return out;
}

}  // namespace

TEST(TrialMerge, MergedTrialsGiveTheJsonAndReportOfOneRun) {
  const auto store = makeStore();
  for (const auto& [protocol, trials] : std::vector<std::pair<std::string, int>>{{"category", 4}, {"category-subsampled", 2}}) {
    const EvaluationOptions o = options(protocol, trials);
    const EvaluationReport full = evaluate(store, o);
    const int n = static_cast<int>(full.splits.size());
    ASSERT_GE(n, 4) << protocol;
    const EvaluationReport merged = mergeTrialReports(trialsThroughJson(store, o, n));
    const nlohmann::json a = withoutSeconds(toJson(full)), b = withoutSeconds(toJson(merged));
    EXPECT_EQ(a.dump(1), b.dump(1)) << protocol;
    EXPECT_FALSE(b.contains("only_trial"));
    EXPECT_EQ(summaryTable(full), summaryTable(merged));
    // The numbers are not trivially equal across trials (else the test proves little).
    const auto& acc = a["results"][0]["accuracy"];
    EXPECT_NE(acc.front(), acc.back()) << protocol;
    if (protocol == "category-subsampled") {
      EXPECT_TRUE(a["results"][0].contains("curve"));
    }
    EXPECT_EQ(a["results"].back()["block_weights"].size(), static_cast<std::size_t>(n));
    EXPECT_EQ(a["results"][0]["train_cv"].size(), static_cast<std::size_t>(n));

    kdes::test::TempDir tmp;
    const auto fa = writeReport(full, (tmp.path() / "full").string());
    const auto fb = writeReport(merged, (tmp.path() / "merged").string());
    ASSERT_EQ(fa.size(), fb.size());
    for (std::size_t i = 0; i < fa.size(); ++i) {
      EXPECT_EQ(std::filesystem::path(fa[i]).filename(), std::filesystem::path(fb[i]).filename());
      EXPECT_EQ(kdes::test::readFileBytes(fa[i]), kdes::test::readFileBytes(fb[i])) << fa[i];
    }
  }
}

TEST(TrialMerge, ATrialAloneHasTheNumbersOfItsSplitInTheFullRun) {
  const auto store = makeStore();
  EvaluationOptions o = options("category", 4);
  o.train_cv = false;
  o.classifier.auto_block_weights = false;
  const EvaluationReport full = evaluate(store, o);
  o.only_split = 3;
  const EvaluationReport t = evaluate(store, o);
  EXPECT_EQ(t.splits[0].name, full.splits[2].name);
  EXPECT_EQ(t.splits[0].seed, full.splits[2].seed);
  EXPECT_EQ(t.splits[0].test, full.splits[2].test);
  for (std::size_t m = 0; m < full.results.size(); ++m) EXPECT_EQ(t.results[m].accuracy.at(0), full.results[m].accuracy.at(2));
  const auto j = toJson(t);
  EXPECT_EQ(j["only_trial"]["index"], 3);
  EXPECT_EQ(j["only_trial"]["of"], 4);
  o.only_split = 5;
  EXPECT_THROW(evaluate(store, o), std::invalid_argument);
  o.only_split = 1;
  o.protocol = "greedy";
  EXPECT_THROW(evaluate(store, o), std::invalid_argument);
}

TEST(TrialMerge, RefusesSetsOfTrialsThatDoNotMakeOneRun) {
  const auto store = makeStore();
  EvaluationOptions o = options("category", 3);
  o.train_cv = false;
  o.classifier.auto_block_weights = false;
  const auto trials = trialsThroughJson(store, o, 3);
  auto expectRefused = [](const std::vector<EvaluationReport>& t, const std::string& why) {
    try {
      mergeTrialReports(t);
      ADD_FAILURE() << "merged; expected: " << why;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  expectRefused({trials[0], trials[1]}, "trial(s) 1 of 3 are missing");  // trials are in order 3, 2, 1
  expectRefused({trials[0], trials[1], trials[1]}, "trial 2 is given twice");
  expectRefused({evaluate(store, [&] { auto x = o; x.only_split = 0; return x; }())}, "not a single trial");
  auto other = trials;
  other[1].protocol = "instance-acf";
  expectRefused(other, "protocol");
  other = trials;
  other[2].failed_frames.clear();
  expectRefused(other, "failed frames");
  EvaluationOptions four = o;
  four.splits.trials = 4;
  four.only_split = 1;
  auto mixed = trials;
  mixed[2] = evaluate(store, four);
  expectRefused(mixed, "splits");
  EXPECT_THROW(reportFromJson(nlohmann::json{{"protocol", "category"}}), std::invalid_argument);
}
