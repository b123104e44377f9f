// LinearSVM (liblinear, and the in-place default): separable data learned perfectly, the same model and
// predictions as Debian's liblinear-train / liblinear-predict, exact save/load, silent
// libraries with captured convergence warnings.
#include "kdes/learning/linear_svm.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "kdes/learning/serialization.h"
#include "test_utils.h"

using kdes::learning::LinearSolver;
using kdes::learning::LinearSVM;
using kdes::learning::LinearSVMParams;

namespace {

// `classes` Gaussian blobs in `dim` dims: centres at distance `sep` scale, noise sd 1.
void blobs(int dim, int classes, int per, float sep, unsigned seed, Eigen::MatrixXf& X,
           std::vector<int>& y, const std::vector<int>& label_of = {}) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  std::mt19937 cgen(12345);  // same centres for train and test sets
  Eigen::MatrixXf C(dim, classes);
  for (int i = 0; i < C.size(); ++i) C(i) = sep * g(cgen);
  X.resize(dim, classes * per);
  y.clear();
  for (int j = 0; j < classes * per; ++j) {
    const int c = j % classes;
    for (int r = 0; r < dim; ++r) X(r, j) = C(r, c) + g(gen);
    y.push_back(label_of.empty() ? c : label_of[c]);
  }
}

double accuracy(const std::vector<int>& a, const std::vector<int>& b) {
  int ok = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ok += a[i] == b[i];
  return static_cast<double>(ok) / static_cast<double>(a.size());
}

bool haveTool(const char* path) { return std::filesystem::exists(path); }

std::vector<int> readLabels(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<int> out;
  double v;
  while (in >> v) out.push_back(static_cast<int>(v));
  return out;
}

// The "w" block of a liblinear model file: nr_feature rows of nr_w values.
Eigen::MatrixXd readLiblinearWeights(const std::filesystem::path& p, int rows, int cols) {
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line) && line != "w") {
  }
  Eigen::MatrixXd W(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) in >> W(i, j);
  return W;
}

}  // namespace

TEST(LinearSVM, LearnsSeparableDataPerfectly) {
  Eigen::MatrixXf X, Xt;
  std::vector<int> y, yt;
  blobs(20, 4, 50, 4.f, 1, X, y, {7, -3, 2, 11});
  blobs(20, 4, 50, 4.f, 2, Xt, yt, {7, -3, 2, 11});
  LinearSVM svm;  // package defaults: -s 1 -c 10, no bias
  const auto& report = svm.fit(X, y);
  EXPECT_TRUE(report.converged) << report.log;
  EXPECT_EQ(svm.predict(X), y);
  EXPECT_EQ(svm.predict(Xt), yt);
  EXPECT_EQ(svm.classes(), (std::vector<int>{-3, 2, 7, 11}));
  // Decision values: rows in classes() order, prediction = argmax.
  const Eigen::MatrixXd dv = svm.decisionValues(Xt);
  ASSERT_EQ(dv.rows(), 4);
  for (int j = 0; j < Xt.cols(); ++j) {
    Eigen::Index r;
    dv.col(j).maxCoeff(&r);
    EXPECT_EQ(svm.classes()[r], yt[j]);
  }
  EXPECT_EQ(svm.model().W.rows(), 20);  // no bias row
}

TEST(LinearSVM, BinaryDecisionValuesAreAntisymmetric) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(10, 2, 40, 3.f, 3, X, y, {5, 1});
  LinearSVMParams p;
  p.bias = 1;
  LinearSVM svm(p);
  svm.fit(X, y);
  EXPECT_EQ(svm.model().W.cols(), 1);
  EXPECT_EQ(svm.model().W.rows(), 11);  // bias row
  const Eigen::MatrixXd dv = svm.decisionValues(X);
  EXPECT_LT((dv.row(0) + dv.row(1)).norm(), 1e-12);
  EXPECT_EQ(svm.predict(X), y);
  for (int j = 0; j < X.cols(); ++j) EXPECT_EQ(dv(y[j] == 1 ? 0 : 1, j) > 0, true);
}

TEST(LinearSVM, OtherSolversAreSelectable) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(8, 3, 30, 4.f, 4, X, y);
  for (LinearSolver s :
       {LinearSolver::L2R_LR, LinearSolver::L2R_L2LOSS_SVC, LinearSolver::L2R_L1LOSS_SVC_DUAL,
        LinearSolver::MCSVM_CS, LinearSolver::L1R_L2LOSS_SVC}) {
    LinearSVMParams p;
    p.solver = s;
    p.C = 1;
    p.implementation = kdes::learning::LinearImplementation::Liblinear;  // the other solvers are liblinear's
    LinearSVM svm(p);
    svm.fit(X, y);
    EXPECT_EQ(svm.predict(X), y) << "solver " << static_cast<int>(s);
  }
}

TEST(LinearSVM, MatchesLiblinearCommandLineTools) {
  KDES_REQUIRE(haveTool("/usr/bin/liblinear-train") && haveTool("/usr/bin/liblinear-predict"),
               "liblinear-tools not installed");
  kdes::test::TempDir tmp("liblinear_tools");
  Eigen::MatrixXf X, Xt;
  std::vector<int> y, yt;
  blobs(30, 5, 60, 0.6f, 5, X, y);  // overlapping classes: predictions are not trivial
  blobs(30, 5, 40, 0.6f, 6, Xt, yt);
  for (int i = 0; i < X.size(); i += 7) X(i) = 0.f;  // some exact zeros (sparse entries)
  const auto train = tmp.path() / "train.txt", test = tmp.path() / "test.txt";
  kdes::learning::writeLibsvmFormat(train.string(), X, y);
  kdes::learning::writeLibsvmFormat(test.string(), Xt, yt);
  const auto model = tmp.path() / "model.txt", out = tmp.path() / "out.txt";
  const std::string cmd1 = "liblinear-train -q -s 1 -c 10 " + train.string() + " " + model.string();
  const std::string cmd2 =
      "liblinear-predict -q " + test.string() + " " + model.string() + " " + out.string();
  ASSERT_EQ(std::system(cmd1.c_str()), 0) << cmd1;
  ASSERT_EQ(std::system(cmd2.c_str()), 0) << cmd2;
  const std::vector<int> theirs = readLabels(out);
  ASSERT_EQ(theirs.size(), yt.size());

  LinearSVMParams lib;
  lib.implementation = kdes::learning::LinearImplementation::Liblinear;
  LinearSVM svm(lib);
  svm.fit(X, y);
  const std::vector<int> ours = svm.predict(Xt);
  EXPECT_EQ(ours, theirs);
  const double acc = accuracy(ours, yt);
  EXPECT_GT(acc, 0.3);
  EXPECT_LT(acc, 1.0);  // the comparison covers mistakes too
  // Same weights: the same computation (the tool prints them with 16-17 digits).
  const Eigen::MatrixXd W = readLiblinearWeights(model, 30, 5);
  EXPECT_LT((W - svm.model().W).cwiseAbs().maxCoeff(), 1e-14 * svm.model().W.cwiseAbs().maxCoeff());
  // The default (in-place, liblinear's path) gives the tool's predictions and its weights
  // to rounding (float x double dot products summed in another order).
  LinearSVM def;
  def.fit(X, y);
  EXPECT_EQ(def.predict(Xt), theirs);
  EXPECT_LT((W - def.model().W).cwiseAbs().maxCoeff(), 1e-9 * W.cwiseAbs().maxCoeff());
}

TEST(LinearSVM, SaveLoadGivesIdenticalDecisions) {
  kdes::test::TempDir tmp("linear_svm_model");
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(12, 3, 30, 1.f, 7, X, y);
  LinearSVMParams p;
  p.bias = 1;
  p.C = 0.5;
  LinearSVM svm(p);
  svm.fit(X, y);
  kdes::io::ModelArchive a;
  kdes::learning::saveLinearSVM(a, "learning/svm", svm);
  const std::string path = (tmp.path() / "m.h5").string();
  a.save(path);
  const LinearSVM back =
      kdes::learning::loadLinearSVM(kdes::io::ModelArchive::load(path), "learning/svm");
  EXPECT_EQ(back.decisionValues(X), svm.decisionValues(X));
  EXPECT_EQ(back.predict(X), svm.predict(X));
  EXPECT_EQ(back.params().C, 0.5);
  EXPECT_EQ(back.params().bias, 1.0);
  EXPECT_THROW(kdes::learning::loadKernelSVM(a, "learning/svm"), kdes::io::ModelFileError);
}

// The params group is read strictly (io::JsonFields): a value of the wrong kind or range,
// a missing key or an unknown one is a BadContent error naming the file and the key, never
// a truncated or silently dropped parameter.
TEST(LinearSVM, ModelParamsAreReadStrictly) {
  kdes::test::TempDir tmp("linear_svm_params");
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(6, 2, 20, 3.f, 11, X, y);
  LinearSVM svm{LinearSVMParams{}};
  svm.fit(X, y);
  kdes::io::ModelArchive a;
  kdes::learning::saveLinearSVM(a, "svm", svm);
  const nlohmann::json good = a.getJson("svm/params");
  const std::string path = (tmp.path() / "m.h5").string();
  auto loadWith = [&](const nlohmann::json& params) {
    kdes::io::ModelArchive b = a;
    b.putJson("svm/params", params);
    b.save(path);
    kdes::learning::loadLinearSVM(kdes::io::ModelArchive::load(path), "svm");
  };
  EXPECT_NO_THROW(loadWith(good));
  struct Case {
    const char* key;
    nlohmann::json value;  // null: remove the key
    const char* message;
  };
  const std::vector<Case> cases = {
      {"solver", 1.5, "key 'solver': value 1.5 is not an integer"},
      {"solver", 1e99, "is not an integer"},
      {"rand_seed", -1, "key 'rand_seed': value -1 is not an integer in [0, 4294967295]"},
      {"C", "10", "key 'C': value \"10\" is not a finite number"},
      {"C", nullptr, "missing key 'C'"},
      {"class_weights", 2, "unknown key 'class_weights'"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    if (c.value.is_null()) j.erase(c.key);
    else j[c.key] = c.value;
    try {
      loadWith(j);
      ADD_FAILURE() << "accepted " << j.dump();
    } catch (const kdes::io::ModelFileError& e) {
      EXPECT_EQ(e.kind(), kdes::io::ModelFileError::Kind::BadContent) << e.what();
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(c.message), std::string::npos) << msg;
    }
  }
}

TEST(LinearSVM, LibraryIsSilentAndNonConvergenceIsReported) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(10, 2, 100, 0.2f, 8, X, y);  // heavily overlapping
  LinearSVMParams p;
  p.C = 1e6;
  p.eps = 1e-12;  // unreachable: the dual solver stops at its iteration limit
  p.implementation = kdes::learning::LinearImplementation::Liblinear;  // the library's printing
  LinearSVM svm(p);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const auto& r = svm.fit(X, y);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  EXPECT_FALSE(r.converged);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("max number of iterations"), std::string::npos) << r.warnings[0];
  EXPECT_FALSE(r.log.empty());
  // A normal fit on separable data converges and reports no warning.
  blobs(10, 2, 100, 4.f, 9, X, y);
  LinearSVM ok;
  EXPECT_TRUE(ok.fit(X, y).converged) << ok.report().log;
  EXPECT_TRUE(ok.report().warnings.empty());
}

TEST(LinearSVM, BadInputFailsClearly) {
  Eigen::MatrixXf X = Eigen::MatrixXf::Random(4, 6);
  EXPECT_THROW(LinearSVM().fit(X, {1, 1, 1, 1, 1, 1}), std::invalid_argument);  // one class
  EXPECT_THROW(LinearSVM().fit(X, {1, 2, 1}), std::invalid_argument);           // sizes
  X(1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(LinearSVM().fit(X, {1, 2, 1, 2, 1, 2}), std::invalid_argument);
  LinearSVMParams p;
  p.C = 0;
  EXPECT_THROW(LinearSVM{p}, std::invalid_argument);
  EXPECT_THROW(LinearSVM().predict(X), std::logic_error);
  LinearSVM svm;
  svm.fit(Eigen::MatrixXf::Random(4, 6), {1, 2, 1, 2, 1, 2});
  EXPECT_THROW(svm.predict(Eigen::MatrixXf::Random(5, 2)), std::invalid_argument);
}
