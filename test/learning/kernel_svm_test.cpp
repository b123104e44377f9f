// KernelSVM over libsvm: non-linear separable data learned perfectly, the same
// predictions as Debian's svm-train / svm-predict, exact save/load (with probabilities),
// seeded stratified folds, a thread-count independent grid search; feature scaling.
#include "kdes/learning/kernel_svm.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <random>

#include "kdes/learning/feature_scaler.h"
#include "kdes/learning/serialization.h"
#include "test_utils.h"

using kdes::learning::KernelSVM;
using kdes::learning::KernelSVMParams;

namespace {

// XOR quadrants: label by sign(x0) * sign(x1), points kept away from the axes.
void xorData(int n, unsigned seed, Eigen::MatrixXf& X, std::vector<int>& y, float margin = 0.2f) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(margin, 1.f), s(0.f, 1.f);
  X.resize(3, n);
  y.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const float a = (s(gen) < 0.5f ? -1.f : 1.f) * u(gen),
                b = (s(gen) < 0.5f ? -1.f : 1.f) * u(gen);
    X.col(j) << a, b, 0.1f * s(gen);
    y[j] = a * b > 0 ? 1 : 2;
  }
}

// Three noisy rings (radius 1, 2, 3): non-linear, overlapping a little.
void rings(int n, unsigned seed, float noise, Eigen::MatrixXf& X, std::vector<int>& y) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> g(0.f, noise);
  std::uniform_real_distribution<float> t(0.f, 6.2831853f);
  X.resize(2, n);
  y.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const int c = j % 3;
    const float r = static_cast<float>(c + 1) + g(gen), a = t(gen);
    X.col(j) << r * std::cos(a), r * std::sin(a);
    y[j] = c;
  }
}

std::vector<int> readLabels(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<int> out;
  double v;
  while (in >> v) out.push_back(static_cast<int>(v));
  return out;
}

}  // namespace

TEST(KernelSVM, LearnsXorPerfectlyWithRbf) {
  Eigen::MatrixXf X, Xt;
  std::vector<int> y, yt;
  xorData(200, 1, X, y);
  xorData(200, 2, Xt, yt);
  KernelSVMParams p;
  p.C = 10;
  p.gamma = 2;
  KernelSVM svm(p);
  const auto& r = svm.fit(X, y);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(svm.predict(X), y);
  EXPECT_EQ(svm.predict(Xt), yt);
  const Eigen::MatrixXd dv = svm.decisionValues(Xt);
  ASSERT_EQ(dv.rows(), 1);
  for (int j = 0; j < Xt.cols(); ++j) EXPECT_EQ(dv(0, j) > 0, yt[j] == svm.model().labels[0]);
}

TEST(KernelSVM, MatchesLibsvmCommandLineTools) {
  KDES_REQUIRE(std::filesystem::exists("/usr/bin/svm-train") && std::filesystem::exists("/usr/bin/svm-predict"),
               "libsvm-tools not installed");
  kdes::test::TempDir tmp("libsvm_tools");
  Eigen::MatrixXf X, Xt;
  std::vector<int> y, yt;
  rings(300, 3, 0.35f, X, y);
  rings(300, 4, 0.35f, Xt, yt);
  const auto train = tmp.path() / "train.txt", test = tmp.path() / "test.txt",
             model = tmp.path() / "model.txt", out = tmp.path() / "out.txt";
  kdes::learning::writeLibsvmFormat(train.string(), X, y);
  kdes::learning::writeLibsvmFormat(test.string(), Xt, yt);
  const std::string cmd1 = "svm-train -q -c 2 -g 0.5 " + train.string() + " " + model.string();
  const std::string cmd2 =
      "svm-predict -q " + test.string() + " " + model.string() + " " + out.string();
  ASSERT_EQ(std::system(cmd1.c_str()), 0) << cmd1;
  ASSERT_EQ(std::system(cmd2.c_str()), 0) << cmd2;
  const std::vector<int> theirs = readLabels(out);
  KernelSVMParams p;
  p.C = 2;
  p.gamma = 0.5;
  KernelSVM svm(p);
  svm.fit(X, y);
  const std::vector<int> ours = svm.predict(Xt);
  ASSERT_EQ(theirs.size(), ours.size());
  EXPECT_EQ(ours, theirs);
  int wrong = 0;
  for (std::size_t i = 0; i < yt.size(); ++i) wrong += ours[i] != yt[i];
  EXPECT_GT(wrong, 0);  // overlapping rings: the comparison covers mistakes
  EXPECT_LT(wrong, 60);
}

TEST(KernelSVM, SaveLoadGivesIdenticalDecisionsAndProbabilities) {
  kdes::test::TempDir tmp("kernel_svm_model");
  Eigen::MatrixXf X;
  std::vector<int> y;
  rings(150, 5, 0.3f, X, y);
  KernelSVMParams p;
  p.C = 4;
  p.gamma = 0.7;
  p.probability = true;
  KernelSVM svm(p);
  svm.fit(X, y);
  const Eigen::MatrixXd prob = svm.predictProbability(X);
  ASSERT_EQ(prob.rows(), 3);
  for (int j = 0; j < X.cols(); ++j) EXPECT_NEAR(prob.col(j).sum(), 1.0, 1e-9);
  // Probability training is seeded: a second fit is identical.
  KernelSVM again(p);
  again.fit(X, y);
  EXPECT_EQ(again.predictProbability(X), prob);

  kdes::io::ModelArchive a;
  kdes::learning::saveKernelSVM(a, "learning/rbf", svm);
  const std::string path = (tmp.path() / "m.h5").string();
  a.save(path);
  const KernelSVM back =
      kdes::learning::loadKernelSVM(kdes::io::ModelArchive::load(path), "learning/rbf");
  EXPECT_EQ(back.decisionValues(X), svm.decisionValues(X));
  EXPECT_EQ(back.predict(X), svm.predict(X));
  EXPECT_EQ(back.predictProbability(X), prob);
}

TEST(KernelSVM, LibraryOutputIsCapturedNotPrinted) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  xorData(60, 6, X, y);
  KernelSVM svm;
  testing::internal::CaptureStdout();
  const auto& r = svm.fit(X, y);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_NE(r.log.find("optimization finished"), std::string::npos) << r.log;
  EXPECT_TRUE(r.warnings.empty());
}

TEST(KernelSVM, StratifiedFoldsAreSeededAndBalanced) {
  std::vector<int> labels;
  for (int i = 0; i < 103; ++i) labels.push_back(i % 4 == 0 ? 9 : (i % 3));
  const auto f = kdes::learning::stratifiedFolds(labels, 5, 42);
  EXPECT_EQ(f, kdes::learning::stratifiedFolds(labels, 5, 42));
  EXPECT_NE(f, kdes::learning::stratifiedFolds(labels, 5, 43));
  for (int c : {0, 1, 2, 9}) {
    std::vector<int> count(5, 0);
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i] == c) ++count[f[i]];
    const auto [mn, mx] = std::minmax_element(count.begin(), count.end());
    EXPECT_LE(*mx - *mn, 1) << "class " << c;
  }
  EXPECT_THROW(kdes::learning::stratifiedFolds(labels, 1, 0), std::invalid_argument);
}

TEST(KernelSVM, StratifiedSubsampleIsSeededProportionalAndKeepsEveryClass) {
  // Five classes of very different sizes (1, 3, 50, 200, 746 samples), interleaved.
  std::vector<int> labels;
  const std::vector<std::pair<int, int>> sizes{{7, 1}, {3, 3}, {-2, 50}, {40, 200}, {5, 746}};
  for (const auto& [c, n] : sizes)
    for (int i = 0; i < n; ++i) labels.push_back(c);
  std::mt19937 gen(3);
  std::shuffle(labels.begin(), labels.end(), gen);
  const std::size_t n = labels.size(), m = 100;
  const auto s = kdes::learning::stratifiedSubsample(labels, m, 42);
  ASSERT_EQ(s.size(), m);
  EXPECT_TRUE(std::is_sorted(s.begin(), s.end()));
  EXPECT_TRUE(std::adjacent_find(s.begin(), s.end()) == s.end());
  EXPECT_GE(s.front(), 0);
  EXPECT_LT(s.back(), static_cast<int>(n));
  for (const auto& [c, nc] : sizes) {
    int got = 0;
    for (int i : s) got += labels[static_cast<std::size_t>(i)] == c;
    // One each, and the other m - 5 shared in proportion to n_c - 1 (largest remainder).
    const double share = 1.0 + static_cast<double>(m - 5) * (nc - 1) / static_cast<double>(n - 5);
    EXPECT_GE(got, 1) << "class " << c;
    EXPECT_LE(std::abs(got - share), 1.0) << "class " << c << ": " << got << " for a share of " << share;
  }
  EXPECT_EQ(s, kdes::learning::stratifiedSubsample(labels, m, 42));
  EXPECT_NE(s, kdes::learning::stratifiedSubsample(labels, m, 43));
  std::vector<int> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = static_cast<int>(i);
  EXPECT_EQ(kdes::learning::stratifiedSubsample(labels, 0, 42), all);
  EXPECT_EQ(kdes::learning::stratifiedSubsample(labels, n, 42), all);
  EXPECT_EQ(kdes::learning::stratifiedSubsample(labels, n + 5, 42), all);
  EXPECT_EQ(kdes::learning::stratifiedSubsample(labels, n - 1, 42).size(), n - 1);
  EXPECT_EQ(kdes::learning::stratifiedSubsample(labels, 5, 42).size(), 5u);  // one per class
  EXPECT_THROW(kdes::learning::stratifiedSubsample(labels, 4, 42), std::invalid_argument);
  // Every sample of a class is reachable: over seeds, the singleton-free classes' picks vary.
  std::vector<int> seen(n, 0);
  for (std::uint64_t seed = 0; seed < 200; ++seed)
    for (int i : kdes::learning::stratifiedSubsample(labels, 10, seed)) seen[static_cast<std::size_t>(i)] = 1;
  for (std::size_t i = 0; i < n; ++i)
    if (labels[i] == 3 || labels[i] == 7) {
      EXPECT_TRUE(seen[i]) << "sample " << i << " never drawn";
    }
}

TEST(KernelSVM, GridSearchFindsAGoodPairAndIgnoresThreadCount) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  rings(180, 7, 0.25f, X, y);
  const std::vector<double> Cs{0.1, 1, 10}, gammas{0.01, 0.5, 2};
  KernelSVMParams base;
  const auto one = kdes::learning::crossValidateGrid(X, y, base, Cs, gammas, 4, 11, 1);
  const auto two = kdes::learning::crossValidateGrid(X, y, base, Cs, gammas, 4, 11, 2);
  EXPECT_EQ(one.accuracy, two.accuracy);
  EXPECT_EQ(one.best_C, two.best_C);
  EXPECT_EQ(one.best_gamma, two.best_gamma);
  EXPECT_EQ(one.accuracy.rows(), 3);
  EXPECT_EQ(one.accuracy.cols(), 3);
  EXPECT_DOUBLE_EQ(one.best_accuracy, one.accuracy.maxCoeff());
  EXPECT_GT(one.best_accuracy, 0.9);
  EXPECT_LT(one.accuracy(0, 0), 0.7);  // tiny C and gamma cannot separate rings
  EXPECT_GE(one.best_gamma, 0.5);
  // The reported accuracy is the CV accuracy computed the obvious way for one pair.
  const auto folds = kdes::learning::stratifiedFolds(y, 4, 11);
  int ok = 0;
  for (int f = 0; f < 4; ++f) {
    std::vector<int> tr, te;
    for (int i = 0; i < X.cols(); ++i) (folds[i] == f ? te : tr).push_back(i);
    Eigen::MatrixXf Xa(2, static_cast<long>(tr.size())), Xb(2, static_cast<long>(te.size()));
    std::vector<int> ya, yb;
    for (std::size_t i = 0; i < tr.size(); ++i) {
      Xa.col(static_cast<long>(i)) = X.col(tr[i]);
      ya.push_back(y[tr[i]]);
    }
    for (std::size_t i = 0; i < te.size(); ++i) {
      Xb.col(static_cast<long>(i)) = X.col(te[i]);
      yb.push_back(y[te[i]]);
    }
    KernelSVMParams p;
    p.C = 1;
    p.gamma = 0.5;
    KernelSVM svm(p);
    svm.fit(Xa, ya);
    const auto pred = svm.predict(Xb);
    for (std::size_t i = 0; i < yb.size(); ++i) ok += pred[i] == yb[i];
  }
  EXPECT_DOUBLE_EQ(one.accuracy(1, 1), static_cast<double>(ok) / X.cols());
}

TEST(FeatureScaler, MinMaxAndStandardize) {
  Eigen::MatrixXf X(3, 4);
  X << 1, 2, 3, 5,     //
      -4, -4, -4, -4,  // constant
      10, 0, 20, 30;
  kdes::learning::FeatureScaler mm;
  mm.fit(X);
  const Eigen::MatrixXf Y = mm.transform(X);
  EXPECT_FLOAT_EQ(Y(0, 0), -1.f);
  EXPECT_FLOAT_EQ(Y(0, 3), 1.f);
  EXPECT_FLOAT_EQ(Y(0, 2), 0.f);
  EXPECT_EQ(Y.row(1).norm(), 0.f);
  EXPECT_FLOAT_EQ(Y(2, 1), -1.f);
  kdes::learning::FeatureScalerParams sp;
  sp.mode = kdes::learning::ScalingMode::Standardize;
  kdes::learning::FeatureScaler st(sp);
  st.fit(X);
  const Eigen::MatrixXd Z = st.transform(X).cast<double>();
  EXPECT_NEAR(Z.row(0).mean(), 0.0, 1e-6);
  EXPECT_NEAR((Z.row(2).array() - Z.row(2).mean()).square().sum() / 3.0, 1.0, 1e-6);
  EXPECT_EQ(Z.row(1).norm(), 0.0);
  kdes::io::ModelArchive a;
  kdes::learning::saveFeatureScaler(a, "scaler", st);
  EXPECT_EQ(kdes::learning::loadFeatureScaler(a, "scaler").transform(X), st.transform(X));
  EXPECT_THROW(st.transform(Eigen::MatrixXf::Zero(2, 1)), std::invalid_argument);
}

TEST(FeatureScaler, LoadingABadRangeIsAModelFileError) {
  Eigen::MatrixXf X(2, 3);
  X << 1, 2, 3,  //
      0, 5, 9;
  kdes::learning::FeatureScaler mm;
  mm.fit(X);
  kdes::io::ModelArchive a;
  kdes::learning::saveFeatureScaler(a, "scaler", mm);
  a.putJson("scaler/params", {{"mode", "minmax"}, {"lower", 1.0}, {"upper", -1.0}});
  try {
    kdes::learning::loadFeatureScaler(a, "scaler");
    ADD_FAILURE() << "a min-max range with upper <= lower loaded";
  } catch (const kdes::io::ModelFileError& e) {
    EXPECT_EQ(e.kind(), kdes::io::ModelFileError::Kind::BadContent) << e.what();
    EXPECT_NE(std::string(e.what()).find("upper must exceed lower"), std::string::npos) << e.what();
  }
}
