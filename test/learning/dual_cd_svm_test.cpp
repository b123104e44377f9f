// The in-place dual coordinate descent linear SVM (learning/dual_cd_svm.h) against
// liblinear 2.3 itself (LinearSVM's Liblinear implementation): the same optimum (weights
// and primal objective within a tight relative tolerance when both solve tightly), the
// same answer at the package's default stopping tolerance (objective within the tolerance's
// reach, predictions the same but for a few borderline points), identical results for any
// thread count and for columns read in place versus copied, the KKT conditions on its own,
// the model file recording the implementation.
#include "kdes/learning/dual_cd_svm.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "kdes/core/dense_dot.h"
#include "kdes/learning/linear_svm.h"
#include "kdes/learning/serialization.h"
#include "test_utils.h"

using kdes::learning::LinearImplementation;
using kdes::learning::LinearSolver;
using kdes::learning::LinearSVM;
using kdes::learning::LinearSVMParams;

namespace {

// `classes` overlapping Gaussian blobs, non-negative like EMK features after the power
// transform, with some exact zeros.
void blobs(int dim, int classes, int per, float sep, unsigned seed, Eigen::MatrixXf& X, std::vector<int>& y,
           const std::vector<int>& label_of = {}) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  std::mt19937 cgen(777);
  Eigen::MatrixXf C(dim, classes);
  for (int i = 0; i < C.size(); ++i) C(i) = sep * g(cgen);
  X.resize(dim, classes * per);
  y.clear();
  for (int j = 0; j < classes * per; ++j) {
    const int c = (j * 7 + j / 3) % classes;
    for (int r = 0; r < dim; ++r) X(r, j) = std::max(0.f, 1.f + C(r, c) + g(gen)) * 0.3f;
    y.push_back(label_of.empty() ? c : label_of[c]);
  }
}

LinearSVM fit(const Eigen::MatrixXf& X, const std::vector<int>& y, LinearImplementation impl, double eps,
              LinearSolver solver = LinearSolver::L2R_L2LOSS_SVC_DUAL, double bias = -1, int threads = 0,
              double C = 10) {
  LinearSVMParams p;
  p.C = C;
  p.implementation = impl;
  p.eps = eps;
  p.solver = solver;
  p.bias = bias;
  p.threads = threads;
  LinearSVM svm(p);
  svm.fit(X, y);
  return svm;
}

// Primal objective of every W column: 1/2 |w|^2 + C sum loss(1 - y w.x), y = +1 for the
// column's class (labels[c], or labels[0] for a single column).
Eigen::VectorXd primal(const LinearSVM& svm, const Eigen::MatrixXf& X, const std::vector<int>& y, bool hinge) {
  const auto& m = svm.model();
  Eigen::MatrixXf Xb = X;
  if (m.bias >= 0) {
    Xb.conservativeResize(X.rows() + 1, Eigen::NoChange);
    Xb.row(X.rows()).setConstant(static_cast<float>(m.bias));
  }
  const Eigen::MatrixXd dv = m.W.transpose() * Xb.cast<double>();
  Eigen::VectorXd out(m.W.cols());
  for (Eigen::Index c = 0; c < m.W.cols(); ++c) {
    double loss = 0;
    for (Eigen::Index i = 0; i < X.cols(); ++i) {
      const double yi = y[static_cast<std::size_t>(i)] == m.labels[static_cast<std::size_t>(c)] ? 1 : -1;
      const double t = std::max(0.0, 1 - yi * dv(c, i));
      loss += hinge ? t : t * t;
    }
    out(c) = 0.5 * m.W.col(c).squaredNorm() + svm.params().C * loss;
  }
  return out;
}

double relDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

int disagreements(const std::vector<int>& a, const std::vector<int>& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

}  // namespace

TEST(DenseDot, MatchesDoubleReferenceAtEveryLength) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (std::size_t n : {0u, 1u, 3u, 4u, 7u, 8u, 15u, 16u, 17u, 33u, 1001u}) {
    std::vector<float> x(n);
    std::vector<double> w(n), w2(n);
    for (std::size_t k = 0; k < n; ++k) {
      x[k] = u(gen);
      w[k] = w2[k] = u(gen);
    }
    double ref = 0, sq = 0;
    for (std::size_t k = 0; k < n; ++k) {
      ref += static_cast<double>(x[k]) * w[k];
      sq += static_cast<double>(x[k]) * x[k];
    }
    EXPECT_NEAR(kdes::core::dotFloatDouble(x.data(), w.data(), n), ref, 1e-13 * (1 + static_cast<double>(n))) << n;
    EXPECT_NEAR(kdes::core::squaredNormFloat(x.data(), n), sq, 1e-13 * (1 + static_cast<double>(n))) << n;
    kdes::core::axpyFloatDouble(-0.75, x.data(), w.data(), n);
    for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(w[k], w2[k] - 0.75 * static_cast<double>(x[k]), 1e-15) << n;
  }
}

// Solved tightly both converge to the unique optimum: weights and objective agree to
// about 1e-6 even though the random orders differ. C = 1: with the package's C = 10 these
// overlapping classes are too ill-conditioned for either solver to reach eps 1e-7 within
// liblinear's 1000 iterations (both stop at the limit, at similar points).
TEST(DualCDSVM, ReachesLiblinearsOptimumWhenSolvedTightly) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(40, 5, 60, 0.5f, 1, X, y);
  const double eps = 1e-7;
  const auto s1 = LinearSolver::L2R_L2LOSS_SVC_DUAL;
  const LinearSVM ours = fit(X, y, LinearImplementation::InPlace, eps, s1, -1, 0, 1.0);
  const LinearSVM ref = fit(X, y, LinearImplementation::Liblinear, eps, s1, -1, 0, 1.0);
  ASSERT_TRUE(ours.report().converged) << ours.report().log;
  ASSERT_TRUE(ref.report().converged) << ref.report().log;
  EXPECT_EQ(ours.model().labels, ref.model().labels);
  EXPECT_LT(relDiff(ours.model().W, ref.model().W), 1e-5);
  const Eigen::VectorXd po = primal(ours, X, y, false), pr = primal(ref, X, y, false);
  EXPECT_LT(((po - pr).array().abs() / pr.array()).maxCoeff(), 1e-9);
  EXPECT_EQ(ours.predict(X), ref.predict(X));
  // The problem is not trivial: training errors exist.
  int errors = 0;
  const auto p = ours.predict(X);
  for (std::size_t i = 0; i < y.size(); ++i) errors += p[i] != y[i];
  EXPECT_GT(errors, 2);
}

TEST(DualCDSVM, HingeLossAndBiasReachLiblinearsOptimum) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(20, 3, 50, 0.6f, 2, X, y, {4, -2, 9});
  const double eps = 1e-7;
  const auto s3 = LinearSolver::L2R_L1LOSS_SVC_DUAL;
  const LinearSVM ours = fit(X, y, LinearImplementation::InPlace, eps, s3, 1.0, 0, 0.1);
  const LinearSVM ref = fit(X, y, LinearImplementation::Liblinear, eps, s3, 1.0, 0, 0.1);
  ASSERT_TRUE(ours.report().converged) << ours.report().log;
  ASSERT_TRUE(ref.report().converged) << ref.report().log;
  EXPECT_EQ(ours.model().labels, ref.model().labels);
  EXPECT_EQ(ours.model().W.rows(), 21);
  const Eigen::VectorXd po = primal(ours, X, y, true), pr = primal(ref, X, y, true);
  EXPECT_LT(((po - pr).array().abs() / pr.array()).maxCoeff(), 1e-6);
  EXPECT_LE(disagreements(ours.predict(X), ref.predict(X)), 1);
}

// Two classes: one weight vector for liblinear's first label; -1/+1 labels are reordered
// +1 first, as liblinear does.
TEST(DualCDSVM, TwoClassesKeepLiblinearsLabelOrder) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(15, 2, 80, 0.6f, 3, X, y, {-1, 1});
  const auto s1 = LinearSolver::L2R_L2LOSS_SVC_DUAL;
  const LinearSVM ours = fit(X, y, LinearImplementation::InPlace, 1e-7, s1, -1, 0, 1.0);
  const LinearSVM ref = fit(X, y, LinearImplementation::Liblinear, 1e-7, s1, -1, 0, 1.0);
  ASSERT_TRUE(ours.report().converged) << ours.report().log;
  ASSERT_TRUE(ref.report().converged) << ref.report().log;
  ASSERT_EQ(ours.model().W.cols(), 1);
  EXPECT_EQ(ours.model().labels, ref.model().labels);
  EXPECT_EQ(ours.model().labels[0], 1);
  EXPECT_LT(relDiff(ours.model().W, ref.model().W), 1e-5);
  EXPECT_EQ(ours.predict(X), ref.predict(X));
}

// At the package's setting (C 10, eps 0.1) both stop early, at different points: each
// within 2 % of the optimum's objective (liblinear itself is about 1 % away here) and
// the same predictions on held-out data but for about 1 %.
TEST(DualCDSVM, AgreesWithLiblinearAtTheDefaultTolerance) {
  Eigen::MatrixXf X, Xt;
  std::vector<int> y, yt;
  blobs(60, 6, 80, 0.5f, 4, X, y);
  blobs(60, 6, 80, 0.5f, 5, Xt, yt);
  const LinearSVM ours = fit(X, y, LinearImplementation::InPlaceParallel, 0);
  const LinearSVM ref = fit(X, y, LinearImplementation::Liblinear, 0);
  const LinearSVM exact = fit(X, y, LinearImplementation::Liblinear, 1e-3);  // near the optimum
  const Eigen::VectorXd po = primal(ours, X, y, false), pr = primal(ref, X, y, false),
                        pe = primal(exact, X, y, false);
  EXPECT_LT(((po - pe).array() / pe.array()).maxCoeff(), 2e-2);
  EXPECT_LT(((pr - pe).array() / pe.array()).maxCoeff(), 2e-2);
  EXPECT_LT(relDiff(ours.model().W, ref.model().W), 0.05);
  EXPECT_LE(disagreements(ours.predict(Xt), ref.predict(Xt)), static_cast<int>(yt.size()) / 100 + 1);
}

TEST(GlibcRand, IsTheCLibrarysRand) {
  for (unsigned seed : {1u, 0u, 42u, 20111u, 4000000000u}) {
    std::srand(seed);
    kdes::learning::GlibcRand r(seed);
    for (int k = 0; k < 2000; ++k) ASSERT_EQ(r(), std::rand()) << "seed " << seed << ", draw " << k;
  }
}

// InPlace follows liblinear's path (its sample order and rand() stream): at the package's
// setting, where both stop early, the weights still agree to rounding, and so do the
// predictions; the per-class orders (InPlaceParallel) stop elsewhere within eps.
TEST(DualCDSVM, FollowsLiblinearsPath) {
  Eigen::MatrixXf X, Xt;
  std::vector<int> y, yt;
  blobs(60, 6, 80, 0.5f, 4, X, y, {3, 1, 7, 2, 9, 5});
  blobs(60, 6, 80, 0.5f, 5, Xt, yt, {3, 1, 7, 2, 9, 5});
  const LinearSVM ours = fit(X, y, LinearImplementation::InPlace, 0);
  const LinearSVM ref = fit(X, y, LinearImplementation::Liblinear, 0);
  const LinearSVM par = fit(X, y, LinearImplementation::InPlaceParallel, 0);
  EXPECT_EQ(ours.model().labels, ref.model().labels);
  EXPECT_LT(relDiff(ours.model().W, ref.model().W), 1e-9);
  EXPECT_EQ(ours.predict(Xt), ref.predict(Xt));
  EXPECT_GT(relDiff(par.model().W, ref.model().W), 1e-6);  // another path
}

TEST(DualCDSVM, IdenticalForAnyThreadCountAndInPlaceColumns) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(33, 7, 40, 0.5f, 6, X, y);
  const auto par = LinearImplementation::InPlaceParallel;
  const LinearSVM one = fit(X, y, par, 0, LinearSolver::L2R_L2LOSS_SVC_DUAL, -1, 1);
  for (int t : {2, 3, 5}) {
    const LinearSVM many = fit(X, y, par, 0, LinearSolver::L2R_L2LOSS_SVC_DUAL, -1, t);
    EXPECT_EQ(many.model().W, one.model().W) << t << " threads";
  }
  // Training on listed columns of a bigger matrix = training on a copy of them.
  std::vector<Eigen::Index> cols;
  std::vector<int> ysub;
  for (Eigen::Index j = 0; j < X.cols(); j += 2) {
    cols.push_back(j);
    ysub.push_back(y[static_cast<std::size_t>(j)]);
  }
  Eigen::MatrixXf copy(X.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t k = 0; k < cols.size(); ++k) copy.col(static_cast<Eigen::Index>(k)) = X.col(cols[k]);
  for (auto impl : {LinearImplementation::InPlace, par}) {
    LinearSVMParams p;
    p.implementation = impl;
    LinearSVM a(p), b(p);
    a.fit(X, cols, ysub);
    b.fit(copy, ysub);
    EXPECT_EQ(a.model().W, b.model().W);
  }
  // Liblinear on listed columns = liblinear on the copy, too.
  LinearSVM c, d;
  c.fit(X, cols, ysub);
  d.fit(copy, ysub);
  EXPECT_EQ(c.model().W, d.model().W);
}

// Independently of liblinear: at a tight tolerance the solution satisfies the primal
// optimality condition w = 2C sum_i y_i max(0, 1 - y_i w.x_i) x_i.
TEST(DualCDSVM, SatisfiesThePrimalOptimalityCondition) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(25, 4, 50, 0.5f, 7, X, y);
  const LinearSVM s = fit(X, y, LinearImplementation::InPlace, 1e-9, LinearSolver::L2R_L2LOSS_SVC_DUAL, -1, 0, 1.0);
  ASSERT_TRUE(s.report().converged) << s.report().log;
  const auto& m = s.model();
  const Eigen::MatrixXd Xd = X.cast<double>();
  for (Eigen::Index c = 0; c < m.W.cols(); ++c) {
    Eigen::VectorXd g = m.W.col(c);
    for (Eigen::Index i = 0; i < X.cols(); ++i) {
      const double yi = y[static_cast<std::size_t>(i)] == m.labels[static_cast<std::size_t>(c)] ? 1 : -1;
      const double t = std::max(0.0, 1 - yi * m.W.col(c).dot(Xd.col(i)));
      g -= 2 * s.params().C * yi * t * Xd.col(i);
    }
    EXPECT_LT(g.norm(), 1e-6 * m.W.col(c).norm()) << "class " << c;
  }
}

TEST(DualCDSVM, ModelFileRecordsTheImplementation) {
  kdes::test::TempDir tmp("dual_cd_model");
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(10, 3, 20, 1.f, 8, X, y);
  const LinearSVM svm = fit(X, y, LinearImplementation::InPlace, 0);
  kdes::io::ModelArchive a;
  kdes::learning::saveLinearSVM(a, "svm", svm);
  EXPECT_EQ(a.getJson("svm/params").at("implementation"), "in-place");
  const std::string path = (tmp.path() / "m.h5").string();
  a.save(path);
  const LinearSVM back = kdes::learning::loadLinearSVM(kdes::io::ModelArchive::load(path), "svm");
  EXPECT_EQ(back.params().implementation, LinearImplementation::InPlace);
  EXPECT_EQ(back.decisionValues(X), svm.decisionValues(X));
  // A file written before the key existed was trained by liblinear.
  nlohmann::json old = a.getJson("svm/params");
  old.erase("implementation");
  a.putJson("svm/params", old);
  a.save(path);
  EXPECT_EQ(kdes::learning::loadLinearSVM(kdes::io::ModelArchive::load(path), "svm").params().implementation,
            LinearImplementation::Liblinear);
  // A solver this build lacks is a clear error naming it.
  old["implementation"] = "gpu-sgd";
  a.putJson("svm/params", old);
  a.save(path);
  try {
    kdes::learning::loadLinearSVM(kdes::io::ModelArchive::load(path), "svm");
    ADD_FAILURE() << "accepted an unknown implementation";
  } catch (const kdes::io::ModelFileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("gpu-sgd"), std::string::npos) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
  }
}

TEST(DualCDSVM, BadInputFailsClearly) {
  Eigen::MatrixXf X = Eigen::MatrixXf::Random(4, 6);
  LinearSVMParams p;
  p.implementation = LinearImplementation::InPlace;
  EXPECT_THROW(LinearSVM(p).fit(X, std::vector<Eigen::Index>{0, 7}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(LinearSVM(p).fit(X, std::vector<Eigen::Index>{0, 1}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(LinearSVM(p).fit(X, std::vector<Eigen::Index>{0, 1}, {1}), std::invalid_argument);
  p.solver = LinearSolver::L2R_LR;  // not a dual SVM: only liblinear has it
  EXPECT_THROW(LinearSVM{p}, std::invalid_argument);
  EXPECT_THROW(kdes::learning::parseLinearImplementation("fast"), std::invalid_argument);
  kdes::learning::DualCDParams dp;
  dp.eps = 0;
  EXPECT_THROW(kdes::learning::trainDualCD(X, {0, 1}, {0, 1}, 2, dp), std::invalid_argument);
}
