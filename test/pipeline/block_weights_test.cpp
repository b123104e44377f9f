// Per-block weights of combined descriptors (ObjectClassifier): the design matrix they
// give (against a slow element-by-element reference), the model round trip (and old
// model files without weights), the automatic choice by cross-validation on the training
// frames only (the test video never influences it), and the --block-weights parser.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kdes/eval/evaluation.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/classifier.h"
#include "test_utils.h"

using namespace kdes;
using pipeline::ClassifierParams;
using pipeline::FeatureSet;
using pipeline::ObjectClassifier;

namespace {

// n frames of `classes` classes; block "spin" (dim 8) separates the classes, block
// "size" (dim 40) is noise of the same scale.
struct Toy {
  FeatureSet X;
  std::vector<std::string> labels;
  std::vector<int> videos;
};

Toy makeToy(int per_class_video, unsigned seed, double separation = 0.6) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 1.f);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  const int classes = 3;
  const std::vector<int> vids{1, 2, 4};
  const int n = classes * static_cast<int>(vids.size()) * per_class_video;
  Toy t;
  Eigen::MatrixXf spin(8, n), size(40, n);
  int j = 0;
  for (int v : vids)
    for (int c = 0; c < classes; ++c)
      for (int k = 0; k < per_class_video; ++k, ++j) {
        for (int r = 0; r < 8; ++r)
          spin(r, j) = static_cast<float>((r % classes == c ? separation : 0.0)) + 0.5f * uni(rng) + 0.05f * noise(rng);
        for (int r = 0; r < 40; ++r) size(r, j) = uni(rng);
        t.labels.push_back("obj_" + std::to_string(c + 1));
        t.videos.push_back(v);
      }
  t.X["spin"] = spin;
  t.X["size"] = size;
  return t;
}

// The slow obvious design matrix: per element sign(x)|x|^p, per frame and block the unit
// L2 norm (l2), times the block weight; blocks stacked in order.
Eigen::MatrixXf slowDesign(const FeatureSet& X, const std::vector<std::string>& blocks,
                           const std::map<std::string, double>& w, double p, bool l2) {
  long rows = 0;
  for (const auto& b : blocks) rows += X.at(b).rows();
  const long n = X.at(blocks[0]).cols();
  Eigen::MatrixXf D(rows, n);
  for (long j = 0; j < n; ++j) {
    long r0 = 0;
    for (const auto& b : blocks) {
      const Eigen::MatrixXf& B = X.at(b);
      std::vector<double> v(B.rows());
      double ss = 0;
      for (long i = 0; i < B.rows(); ++i) {
        const double x = B(i, j);
        v[i] = (x > 0 ? 1 : x < 0 ? -1 : 0) * std::pow(std::abs(x), p);
        ss += v[i] * v[i];
      }
      const double norm = l2 && ss > 0 ? std::sqrt(ss) : 1.0;
      const double wb = w.count(b) ? w.at(b) : 1.0;
      for (long i = 0; i < B.rows(); ++i) D(r0 + i, j) = static_cast<float>(v[i] / norm * wb);
      r0 += B.rows();
    }
  }
  return D;
}

void expectNear(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-5f * std::max(1.f, b.cwiseAbs().maxCoeff()));
}

}  // namespace

TEST(BlockWeights, DesignMatrixMatchesSlowReference) {
  const Toy t = makeToy(5, 1);
  const std::vector<std::string> blocks{"spin", "size"};
  for (const std::string norm : {"l2", "none"}) {
    ClassifierParams p;
    p.block_normalization = norm;
    p.block_weights = {{"spin", 2.0}, {"size", 0.5}};
    ObjectClassifier c(p);
    c.fit(t.X, blocks, t.labels);
    EXPECT_EQ(c.blockWeights().at("spin"), 2.0);
    EXPECT_EQ(c.blockWeights().at("size"), 0.5);
    const Eigen::MatrixXf D = c.designMatrix(t.X);
    expectNear(D, slowDesign(t.X, blocks, p.block_weights, 0.3, norm == "l2"));
    // and it is not the unweighted matrix (the weights really act)
    const Eigen::MatrixXf U = slowDesign(t.X, blocks, {}, 0.3, norm == "l2");
    EXPECT_GT((D - U).cwiseAbs().maxCoeff(), 0.1f);
    // a block not listed has weight 1
    ClassifierParams q = p;
    q.block_weights = {{"spin", 3.0}};
    ObjectClassifier c2(q);
    c2.fit(t.X, blocks, t.labels);
    EXPECT_EQ(c2.blockWeights().at("size"), 1.0);
    expectNear(c2.designMatrix(t.X), slowDesign(t.X, blocks, {{"spin", 3.0}}, 0.3, norm == "l2"));
  }
  // One descriptor: no block normalisation, no weight (a global scale would only change C).
  ClassifierParams p;
  p.block_weights = {{"spin", 4.0}};
  ObjectClassifier c(p);
  c.fit(t.X, {"spin"}, t.labels);
  EXPECT_EQ(c.blockWeights().at("spin"), 1.0);
  expectNear(c.designMatrix(t.X), slowDesign(t.X, {"spin"}, {}, 0.3, false));
}

TEST(BlockWeights, BadWeightsAreRejected) {
  for (double bad : std::vector<double>{0.0, -1.0, std::nan(""), INFINITY}) {
    ClassifierParams p;
    p.block_weights = {{"spin", bad}};
    EXPECT_THROW(ObjectClassifier{p}, std::invalid_argument) << bad;
  }
  ClassifierParams p;
  p.auto_block_weights = true;
  p.block_weight_grid = {};
  EXPECT_THROW(ObjectClassifier{p}, std::invalid_argument);
  p.block_weight_grid = {1, -2};
  EXPECT_THROW(ObjectClassifier{p}, std::invalid_argument);
}

TEST(BlockWeights, ModelRoundTripKeepsWeights) {
  const Toy t = makeToy(5, 2);
  const std::vector<std::string> blocks{"spin", "size"};
  ClassifierParams p;
  p.block_weights = {{"spin", 2.0}, {"size", 0.5}};
  ObjectClassifier c(p);
  c.fit(t.X, blocks, t.labels);
  test::TempDir dir("kdes_bw");
  const std::string file = (dir.path() / "clf.h5").string();
  {
    io::ModelArchive a;
    c.save(a, "classifier");
    a.save(file);
  }
  io::ModelArchive a = io::ModelArchive::load(file);
  const ObjectClassifier back = ObjectClassifier::load(a, "classifier");
  EXPECT_EQ(back.blockWeights(), c.blockWeights());
  EXPECT_EQ(back.designMatrix(t.X), c.designMatrix(t.X));
  EXPECT_EQ(back.scores(t.X), c.scores(t.X));

  // A model file written before block weights existed: no key -> every weight 1.
  nlohmann::json params = a.getJson("classifier/params");
  ASSERT_TRUE(params.contains("block_weights"));
  params.erase("block_weights");
  params.erase("auto_block_weights");
  a.remove("classifier/params");
  a.putJson("classifier/params", params);
  const ObjectClassifier old = ObjectClassifier::load(a, "classifier");
  for (const auto& b : blocks) EXPECT_EQ(old.blockWeights().at(b), 1.0) << b;
  expectNear(old.designMatrix(t.X), slowDesign(t.X, blocks, {}, 0.3, true));

  // A parameter this build does not know (a newer writer's) is an error naming it, never
  // silently ignored.
  nlohmann::json newer = params;
  newer["block_weights"] = {{"spin", 2.0}};
  newer["block_bias"] = {{"spin", 0.1}};
  a.remove("classifier/params");
  a.putJson("classifier/params", newer);
  try {
    ObjectClassifier::load(a, "classifier");
    ADD_FAILURE() << "unknown parameter accepted";
  } catch (const io::ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("block_bias"), std::string::npos) << e.what();
  }

  // A corrupt weight is a clear model-file error.
  params["block_weights"] = {{"spin", -1.0}};
  a.remove("classifier/params");
  a.putJson("classifier/params", params);
  EXPECT_THROW(ObjectClassifier::load(a, "classifier"), io::ModelFileError);
}

TEST(BlockWeights, AutoFavoursTheInformativeBlockAndIsDeterministic) {
  const Toy t = makeToy(8, 3, 0.25);
  const std::vector<std::string> blocks{"spin", "size"};
  ClassifierParams p;
  p.auto_block_weights = true;
  p.block_weight_grid = {0.25, 0.5, 1, 2, 4};
  ObjectClassifier c(p);
  c.fit(t.X, blocks, t.labels, t.videos);
  const auto w = c.blockWeights();
  EXPECT_GT(w.at("spin"), w.at("size")) << pipeline::formatBlockWeights(w);
  bool noted = false;
  for (const auto& n : c.notes()) noted = noted || n.find("3 folds by group") != std::string::npos;
  EXPECT_TRUE(noted);
  // The design matrix uses the chosen weights.
  expectNear(c.designMatrix(t.X), slowDesign(t.X, blocks, w, 0.3, true));
  ObjectClassifier again(p);
  again.fit(t.X, blocks, t.labels, t.videos);
  EXPECT_EQ(again.blockWeights(), w);
  // Without groups: a seeded 2-fold split, deterministic too.
  ObjectClassifier s1(p), s2(p);
  s1.fit(t.X, blocks, t.labels);
  s2.fit(t.X, blocks, t.labels);
  EXPECT_EQ(s1.blockWeights(), s2.blockWeights());
  EXPECT_GT(s1.blockWeights().at("spin"), s1.blockWeights().at("size"));
}

// instance-lso through eval::evaluate: permuting the test video's labels and replacing
// its features changes the test accuracy but never the chosen weights.
TEST(BlockWeights, AutoNeverLooksAtTestFrames) {
  const Toy t = makeToy(8, 4, 0.25);
  auto store = [&](bool scramble_test) {
    pipeline::FeatureStore s;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> uni(0.f, 1.f);
    for (std::size_t j = 0; j < t.labels.size(); ++j) {
      frames::FrameId id;
      id.category = "obj";
      id.instance = std::stoi(t.labels[j].substr(4));
      id.video = t.videos[j];
      id.frame = static_cast<int>(j) + 1;
      std::map<std::string, Eigen::VectorXf> f{{"spin", t.X.at("spin").col(static_cast<Eigen::Index>(j))},
                                               {"size", t.X.at("size").col(static_cast<Eigen::Index>(j))}};
      if (scramble_test && id.video == 2) {
        id.instance = id.instance % 3 + 1;  // permuted labels
        for (auto& [name, v] : f)
          for (Eigen::Index r = 0; r < v.size(); ++r) v[r] = uni(rng);
      }
      s.add(id, f);
    }
    return s;
  };
  eval::EvaluationOptions eo;
  eo.protocol = "instance-lso";
  eo.descriptors = {"spin", "size"};
  eo.combine = true;
  eo.classifier.auto_block_weights = true;
  eo.classifier.block_weight_grid = {0.25, 0.5, 1, 2, 4};
  eo.train_cv = true;  // the training-only score must not see the test frames either
  const auto a = eval::evaluate(store(false), eo);
  const auto b = eval::evaluate(store(true), eo);
  ASSERT_EQ(a.results.size(), 3u);
  ASSERT_EQ(a.results[2].block_weights.size(), 1u);
  ASSERT_EQ(b.results[2].block_weights.size(), 1u);
  EXPECT_EQ(a.results[2].block_weights[0], b.results[2].block_weights[0]);
  EXPECT_GT(a.results[2].block_weights[0].at("spin"), a.results[2].block_weights[0].at("size"));
  EXPECT_GT(a.results[2].summary.mean, b.results[2].summary.mean + 0.2);  // the test really changed
  for (std::size_t m = 0; m < a.results.size(); ++m) {
    ASSERT_EQ(a.results[m].train_cv.size(), 1u);
    EXPECT_EQ(a.results[m].train_cv, b.results[m].train_cv) << a.results[m].name;
  }
  EXPECT_GT(a.results[0].train_cv[0], 0.6);   // spin separates the classes across videos
  EXPECT_LT(a.results[1].train_cv[0], 0.6);   // size is noise (3 classes: chance 1/3)
  // ... and the weights are reported in the JSON.
  const auto j = eval::toJson(a);
  EXPECT_EQ(j["results"][2]["block_weights"][0]["spin"].get<double>(), a.results[2].block_weights[0].at("spin"));
}

TEST(BlockWeights, ParseAndFormat) {
  const std::vector<std::string> used{"depth-gradient", "depth-lbp", "size", "spin"};
  const auto w = pipeline::parseBlockWeights(" spin=2, depth-lbp = 0.5", used);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w.at("spin"), 2.0);
  EXPECT_EQ(w.at("depth-lbp"), 0.5);
  EXPECT_EQ(pipeline::formatBlockWeights(w), "depth-lbp=0.5,spin=2");
  EXPECT_EQ(pipeline::parseBlockWeights(pipeline::formatBlockWeights(w), used), w);
  auto message = [&](const std::string& text) {
    try {
      pipeline::parseBlockWeights(text, used);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("rgb-lbp=2").find("not one of the descriptors used"), std::string::npos);
  EXPECT_NE(message("rgb-lbp=2").find("depth-gradient, depth-lbp, size, spin"), std::string::npos);
  EXPECT_NE(message("spin").find("NAME=WEIGHT"), std::string::npos);
  EXPECT_NE(message("spin=two").find("not a number"), std::string::npos);
  EXPECT_NE(message("spin=2x").find("not a number"), std::string::npos);
  EXPECT_NE(message("spin=").find("not a number"), std::string::npos);
  EXPECT_NE(message("spin=0").find("> 0"), std::string::npos);
  EXPECT_NE(message("spin=-1").find("> 0"), std::string::npos);
  EXPECT_NE(message("spin=inf").find("> 0"), std::string::npos);
  EXPECT_NE(message("spin=nan").find("> 0"), std::string::npos);
  EXPECT_NE(message("spin=1,spin=2").find("twice"), std::string::npos);
  EXPECT_NE(message("=2").find("no descriptor name"), std::string::npos);
  EXPECT_NE(message("").find("empty"), std::string::npos);
  // Without a list of allowed names, any name is accepted.
  EXPECT_EQ(pipeline::parseBlockWeights("anything=3").at("anything"), 3.0);
}

TEST(LateFusion, ScoresAreTheWeightedScaledSumOfPerDescriptorClassifiers) {
  const Toy t = makeToy(8, 5, 0.25);
  const std::vector<std::string> blocks{"spin", "size"};
  ClassifierParams p;
  EXPECT_EQ(p.combination, "concatenation");  // the default (docs/results.md)
  p.combination = "late-fusion";
  ObjectClassifier c(p);
  c.fit(t.X, blocks, t.labels, t.videos);  // 3 folds by video
  const auto w = c.blockWeights();
  // The informative block outweighs the noise block (which may be dropped, weight 0).
  EXPECT_GT(w.at("spin"), w.at("size")) << pipeline::formatBlockWeights(w);
  bool noted = false;
  for (const auto& n : c.notes()) noted = noted || n.find("late fusion of 2 descriptors") != std::string::npos;
  EXPECT_TRUE(noted);
  // Scores = sum_d w_d s_d S_d with S_d the descriptor's own classifier on all frames; the
  // scale s_d is stored in the model, so rebuild the sum from a round trip and the parts.
  test::TempDir dir("kdes_lf");
  const std::string file = (dir.path() / "clf.h5").string();
  {
    io::ModelArchive a;
    c.save(a, "classifier");
    a.save(file);
  }
  const io::ModelArchive a = io::ModelArchive::load(file);
  const ObjectClassifier back = ObjectClassifier::load(a, "classifier");
  EXPECT_EQ(back.blockWeights(), w);
  EXPECT_EQ(back.scores(t.X), c.scores(t.X));
  const nlohmann::json params = a.getJson("classifier/params");
  EXPECT_EQ(params.at("combination"), "late-fusion");
  Eigen::MatrixXd want = Eigen::MatrixXd::Zero(3, t.labels.size());
  ClassifierParams single;  // one descriptor: the combination does not apply
  for (const auto& b : blocks) {
    if (w.at(b) == 0) continue;
    ObjectClassifier s(single);
    s.fit(t.X, {b}, t.labels);
    want += w.at(b) * params.at("fusion_scales").at(b).get<double>() * s.scores(t.X);
  }
  EXPECT_LT((c.scores(t.X) - want).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, want.cwiseAbs().maxCoeff()));
  // Deterministic.
  ObjectClassifier again(p);
  again.fit(t.X, blocks, t.labels, t.videos);
  EXPECT_EQ(again.scores(t.X), c.scores(t.X));
  // Given block weights mean the concatenation (their design matrix), as before.
  ClassifierParams q = p;
  q.block_weights = {{"spin", 2.0}};
  ObjectClassifier cat(q);
  cat.fit(t.X, blocks, t.labels, t.videos);
  expectNear(cat.designMatrix(t.X), slowDesign(t.X, blocks, {{"spin", 2.0}}, 0.3, true));
  EXPECT_EQ(ObjectClassifier::load(a, "classifier").classes(), c.classes());
  EXPECT_THROW(ObjectClassifier{[] { ClassifierParams b; b.combination = "vote"; return b; }()}, std::invalid_argument);
}

TEST(ValidationGroups, CategoryFoldsAreByInstanceAndInstanceFoldsByVideo) {
  std::vector<frames::FrameId> f;
  for (int inst : {1, 3, 5, 7})
    for (int v : {1, 2}) f.push_back({"apple", inst, v, 1});
  f.push_back({"ball", 2, 1, 1});
  const auto g = eval::validationGroups(f, eval::LabelKind::Category, 3);
  const std::vector<int> want{0, 0, 1, 1, 2, 2, 0, 0, 0};  // apple 1, 3, 5, 7 -> 0, 1, 2, 0; ball 2 -> 0
  EXPECT_EQ(g, want);
  const auto gv = eval::validationGroups(f, eval::LabelKind::Instance);
  EXPECT_EQ(gv, (std::vector<int>{1, 2, 1, 2, 1, 2, 1, 2, 1}));
}
