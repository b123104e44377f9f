// The covariance classifier's (C, gamma) grid search on a stratified subsample
// (ObjectClassifier, ClassifierParams::rbf_grid_frames): with at most rbf_grid_frames
// training frames the answer is the plain grid search's (same C, gamma, support vectors,
// model entries); with more, the grid runs on the subsample, lands in the known good region
// of a synthetic problem, the SVM is trained on every frame, and the model records it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kdes/io/model_archive.h"
#include "kdes/learning/serialization.h"
#include "kdes/pipeline/classifier.h"
#include "test_utils.h"

using namespace kdes;
using pipeline::ClassifierParams;
using pipeline::FeatureSet;
using pipeline::ObjectClassifier;

namespace {

struct Problem {
  FeatureSet X;
  std::vector<std::string> labels;
  std::vector<int> y;  // class index (names c0 < c1 < ... in natural order)
};

// `classes` Gaussian classes in `dim` dimensions, means N(0, sep^2), unit noise: a
// covariance-like block (standardised by the classifier) of moderate difficulty.
Problem gaussians(int classes, int per_class, int dim, unsigned seed, float sep) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  Eigen::MatrixXf means(dim, classes);
  for (Eigen::Index i = 0; i < means.size(); ++i) means(i) = sep * g(gen);
  Problem p;
  Eigen::MatrixXf X(dim, classes * per_class);
  for (int j = 0; j < X.cols(); ++j) {
    const int c = j % classes;
    for (int r = 0; r < dim; ++r) X(r, j) = means(r, c) + g(gen);
    p.labels.push_back("c" + std::to_string(c));
    p.y.push_back(c);
  }
  p.X["covariance"] = std::move(X);
  return p;
}

// A 4 x 4 checkerboard of two classes on [-2, 2]^2 (uniform points): only a narrow kernel
// (gamma about 1 on standardised features) resolves the cells; a wide one (gamma <= 0.1)
// sees two overlapping blobs, whatever C.
Problem checkerboard(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(-2.f, 2.f);
  Problem p;
  Eigen::MatrixXf X(2, n);
  for (int j = 0; j < n; ++j) {
    const float a = u(gen), b = u(gen);
    const int c = (static_cast<int>(std::floor(a)) + static_cast<int>(std::floor(b)) + 4) % 2;
    X.col(j) << a, b;
    p.labels.push_back("c" + std::to_string(c));
    p.y.push_back(c);
  }
  p.X["covariance"] = std::move(X);
  return p;
}

io::ModelArchive saved(const ObjectClassifier& c) {
  io::ModelArchive a;
  c.save(a, "classifier");
  return a;
}

void expectSameSvm(const io::ModelArchive& a, const io::ModelArchive& b) {
  EXPECT_EQ(a.getJson("classifier/params"), b.getJson("classifier/params"));
  EXPECT_EQ(a.getJson("classifier/svm/params"), b.getJson("classifier/svm/params"));
  for (const char* m : {"support_vectors", "sv_coef", "rho"})
    EXPECT_EQ(a.getMatrix<Eigen::MatrixXd>(std::string("classifier/svm/") + m),
              b.getMatrix<Eigen::MatrixXd>(std::string("classifier/svm/") + m))
        << m;
  EXPECT_EQ(a.getInts("classifier/svm/nSV"), b.getInts("classifier/svm/nSV"));
}

}  // namespace

TEST(RbfGrid, FewerFramesThanTheLimitGiveThePlainGridSearchAnswer) {
  const Problem p = gaussians(6, 40, 30, 1, 0.45f);  // 240 frames
  ClassifierParams params;                          // rbf_grid_frames 4000
  ASSERT_GT(params.rbf_grid_frames, p.labels.size());
  ObjectClassifier c(params);
  c.fit(p.X, {"covariance"}, p.labels);
  const io::ModelArchive a = saved(c);
  EXPECT_FALSE(a.getJson("classifier/params").contains("rbf_grid"));  // entries as before the option

  // The plain path, step by step: standardise, grid search on every frame, train on every frame.
  learning::FeatureScalerParams sp;
  sp.mode = learning::ScalingMode::Standardize;
  learning::FeatureScaler scaler(sp);
  scaler.fit(p.X.at("covariance"));
  const Eigen::MatrixXf D = scaler.transform(p.X.at("covariance"));
  const auto gs = learning::crossValidateGrid(D, p.y, params.kernel, params.Cs, params.gammas, params.folds,
                                              params.seed, params.threads);
  EXPECT_GT(gs.accuracy.maxCoeff() - gs.accuracy.minCoeff(), 0.1);  // the grid's choice matters here
  learning::KernelSVMParams kp = params.kernel;
  kp.C = gs.best_C;
  kp.gamma = gs.best_gamma;
  learning::KernelSVM plain(kp);
  plain.fit(D, p.y);
  const learning::KernelSVM ours = learning::loadKernelSVM(a, "classifier/svm");
  EXPECT_EQ(ours.params().C, gs.best_C);
  EXPECT_EQ(ours.model().gamma, gs.best_gamma);
  EXPECT_EQ(ours.model().support_vectors, plain.model().support_vectors);
  EXPECT_EQ(ours.model().sv_coef, plain.model().sv_coef);
  EXPECT_EQ(ours.model().rho, plain.model().rho);

  // The limit itself (exactly as many frames) and 0 (no limit) give the same model.
  for (std::size_t limit : {p.labels.size(), std::size_t{0}}) {
    ClassifierParams q = params;
    q.rbf_grid_frames = limit;
    ObjectClassifier d(q);
    d.fit(p.X, {"covariance"}, p.labels);
    expectSameSvm(saved(d), a);
    EXPECT_EQ(d.notes(), c.notes()) << limit;
  }
  // One frame fewer than the training set: the grid runs on a subsample (and says so).
  ClassifierParams q = params;
  q.rbf_grid_frames = p.labels.size() - 1;
  ObjectClassifier d(q);
  d.fit(p.X, {"covariance"}, p.labels);
  ASSERT_TRUE(saved(d).getJson("classifier/params").contains("rbf_grid"));
  EXPECT_NE(d.notes().front().find("subsample of 239 of 240 frames"), std::string::npos) << d.notes().front();
}

TEST(RbfGrid, SubsampledGridFindsTheKnownGoodRegionAndTrainsOnEveryFrame) {
  const Problem train = checkerboard(1500, 5), test = checkerboard(1000, 6);
  ClassifierParams params;
  params.Cs = {1, 10, 100};
  params.rbf_grid_frames = 500;
  ObjectClassifier c(params);
  c.fit(train.X, {"covariance"}, train.labels);
  ASSERT_FALSE(c.notes().empty());
  EXPECT_NE(c.notes().front().find("subsample of 500 of 1500 frames"), std::string::npos) << c.notes().front();
  const io::ModelArchive a = saved(c);
  const nlohmann::json rg = a.getJson("classifier/params").at("rbf_grid");
  EXPECT_EQ(rg.at("max_frames"), 500);
  EXPECT_EQ(rg.at("frames"), 500);
  EXPECT_EQ(rg.at("seed"), params.seed);
  const learning::KernelSVM svm = learning::loadKernelSVM(a, "classifier/svm");
  const double C = svm.params().C, gamma = svm.model().gamma;

  // The known good region: the full grid's cross-validated accuracy on every frame (about
  // 0.88-0.97 at gamma 1, at most 0.62 below). A narrow kernel resolves the cells.
  const Eigen::MatrixXf D = c.designMatrix(train.X);
  const auto full = learning::crossValidateGrid(D, train.y, params.kernel, params.Cs, params.gammas, params.folds,
                                                params.seed, params.threads);
  EXPECT_LT(full.accuracy.leftCols(3).maxCoeff(), full.best_accuracy - 0.1);  // gamma <= 0.1: out of the region
  EXPECT_EQ(gamma, 1.0);
  const auto ci = std::find(params.Cs.begin(), params.Cs.end(), C) - params.Cs.begin();
  const auto gi = std::find(params.gammas.begin(), params.gammas.end(), gamma) - params.gammas.begin();
  ASSERT_LT(ci, static_cast<long>(params.Cs.size()));
  ASSERT_LT(gi, static_cast<long>(params.gammas.size()));
  EXPECT_GE(full.accuracy(ci, gi), full.best_accuracy - 0.01) << "C " << C << ", gamma " << gamma;

  // Trained once on every frame with the chosen pair.
  learning::KernelSVMParams kp = params.kernel;
  kp.C = C;
  kp.gamma = gamma;
  learning::KernelSVM all(kp);
  all.fit(D, train.y);
  EXPECT_EQ(svm.model().support_vectors, all.model().support_vectors);
  EXPECT_EQ(svm.model().rho, all.model().rho);
  const std::vector<std::string> pred = c.predict(test.X);
  int ok = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) ok += pred[i] == test.labels[i];
  EXPECT_GT(ok, 0.9 * static_cast<double>(pred.size()));

  // The model round trip keeps the record; a bad record is a model-file error.
  const ObjectClassifier back = ObjectClassifier::load(a, "classifier");
  EXPECT_EQ(back.predict(test.X), pred);
  EXPECT_EQ(saved(back).getJson("classifier/params"), a.getJson("classifier/params"));
  io::ModelArchive bad = a;
  nlohmann::json params_json = bad.getJson("classifier/params");
  params_json["rbf_grid"]["frames"] = 501;
  bad.remove("classifier/params");
  bad.putJson("classifier/params", params_json);
  EXPECT_THROW(ObjectClassifier::load(bad, "classifier"), io::ModelFileError);
}

TEST(RbfGrid, SubsampledChoiceIsSeededAndIgnoresThreadCount) {
  const Problem p = gaussians(8, 60, 20, 9, 0.4f);  // 480 frames, grid on 200
  ClassifierParams params;
  params.rbf_grid_frames = 200;
  params.threads = 1;
  ObjectClassifier one(params);
  one.fit(p.X, {"covariance"}, p.labels);
  params.threads = 2;
  ObjectClassifier two(params);
  two.fit(p.X, {"covariance"}, p.labels);
  expectSameSvm(saved(one), saved(two));
  EXPECT_EQ(one.notes(), two.notes());
}
