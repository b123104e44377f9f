// ObjectClassifier without copies of the features: training on listed frames of the
// features (fitColumns) and on one design matrix built in place of the store's blocks
// (takeDesign / fitDesign / scoresDesign) give exactly the results of training on copies
// of those frames, with either linear SVM implementation; eval::evaluate on a store it
// may consume gives exactly the report of evaluate on a kept store.
#include <gtest/gtest.h>

#include <random>

#include "kdes/eval/evaluation.h"
#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/feature_store.h"

using namespace kdes;
using learning::LinearImplementation;
using pipeline::ClassifierParams;
using pipeline::FeatureSet;
using pipeline::ObjectClassifier;

namespace {

// 4 instances of 2 categories, videos 1, 2, 4, 12 frames each; three non-negative blocks.
pipeline::FeatureStore toyStore(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  pipeline::FeatureStore s;
  const std::vector<int> videos{1, 2, 4};
  for (int inst = 0; inst < 4; ++inst)
    for (int v : videos)
      for (int f = 1; f <= 12; ++f) s.frames.push_back({inst < 2 ? "apple" : "ball", inst % 2 + 1, v, f});
  const auto n = static_cast<Eigen::Index>(s.frames.size());
  const std::vector<std::pair<std::string, int>> blocks{{"spin", 30}, {"size", 17}, {"depth-lbp", 24}};
  for (const auto& [name, dim] : blocks) {
    Eigen::MatrixXf m(dim, n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const int inst = static_cast<int>(j) / 36;
      for (int r = 0; r < dim; ++r) m(r, j) = (r % 4 == inst ? 0.5f : 0.f) + u(rng);
    }
    s.features[name] = m;
  }
  return s;
}

FeatureSet pick(const FeatureSet& X, const std::vector<int>& cols) {
  FeatureSet out;
  for (const auto& [n, m] : X) {
    Eigen::MatrixXf c(m.rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t k = 0; k < cols.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = m.col(cols[k]);
    out[n] = c;
  }
  return out;
}

}  // namespace

TEST(ClassifierMemory, ListedFramesAndOneDesignMatrixEqualCopies) {
  const pipeline::FeatureStore store = toyStore(1);
  const std::vector<std::string> descs{"spin", "size", "depth-lbp"};
  std::vector<int> train, test;
  std::vector<std::string> ytr;
  for (int j = 0; j < static_cast<int>(store.size()); ++j) {
    if (store.frames[static_cast<std::size_t>(j)].video == 2) {
      test.push_back(j);
    } else {
      train.push_back(j);
      ytr.push_back(store.frames[static_cast<std::size_t>(j)].instanceName());
    }
  }
  for (auto impl : {LinearImplementation::Liblinear, LinearImplementation::InPlace}) {
    ClassifierParams p;
    p.linear.implementation = impl;
    p.block_weights = {{"size", 0.5}};
    ObjectClassifier copied(p), listed(p), design(p);
    copied.fit(pick(store.features, train), descs, ytr);
    listed.fitColumns(store.features, train, descs, ytr);
    const FeatureSet Xte = pick(store.features, test);
    const Eigen::MatrixXd s0 = copied.scores(Xte);
    EXPECT_EQ(listed.scores(Xte), s0);
    ASSERT_TRUE(design.fixedDesign(descs));
    FeatureSet consumed = store.features;
    const Eigen::MatrixXf D = design.takeDesign(consumed, descs);
    for (const auto& [n, m] : consumed) EXPECT_EQ(m.size(), 0) << n << " was not released";
    EXPECT_EQ(D, copied.designMatrix(store.features));
    design.fitDesign(D, train, descs, ytr);
    EXPECT_EQ(design.scoresDesign(D, test), s0);
    EXPECT_EQ(design.predictDesign(D, test), copied.predict(Xte));
    EXPECT_EQ(design.classes(), copied.classes());
  }
  // Covariance blocks and automatic weights depend on the training frames.
  ClassifierParams p;
  EXPECT_FALSE(ObjectClassifier(p).fixedDesign({"spin", "covariance"}));
  p.auto_block_weights = true;
  ObjectClassifier autow(p);
  EXPECT_FALSE(autow.fixedDesign(descs));
  FeatureSet X = store.features;
  EXPECT_THROW(autow.takeDesign(X, descs), std::logic_error);
  EXPECT_EQ(X.at("spin").cols(), static_cast<Eigen::Index>(store.size()));  // nothing released
}

TEST(ClassifierMemory, ConsumingEvaluationGivesTheSameReport) {
  for (auto impl : {LinearImplementation::Liblinear, LinearImplementation::InPlace}) {
    eval::EvaluationOptions o;
    o.protocol = "instance-lso";
    o.combine = true;
    o.train_cv = true;
    o.classifier.linear.implementation = impl;
    pipeline::FeatureStore store = toyStore(2);
    const eval::EvaluationReport kept = eval::evaluate(store, o);
    std::vector<std::string> lines;
    o.log = [&](const std::string& m) { lines.push_back(m); };
    const eval::EvaluationReport consumed = eval::evaluate(std::move(store), o);
    ASSERT_EQ(kept.results.size(), consumed.results.size());
    for (std::size_t i = 0; i < kept.results.size(); ++i) {
      EXPECT_EQ(kept.results[i].accuracy, consumed.results[i].accuracy) << kept.results[i].name;
      EXPECT_EQ(kept.results[i].confusion.counts, consumed.results[i].confusion.counts) << kept.results[i].name;
      EXPECT_EQ(kept.results[i].train_cv, consumed.results[i].train_cv) << kept.results[i].name;
    }
    bool said = false;
    for (const auto& l : lines) said = said || l.find("one design matrix") != std::string::npos;
    EXPECT_TRUE(said) << "the consuming path was not taken";
    EXPECT_GT(kept.results.back().summary.mean, 0.5);  // the toy problem is learnable
  }
}
