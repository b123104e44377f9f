// The dual coordinate descent over blocks of samples (learning/blocked_dual_cd_svm.h)
// against the in-place solver on the whole matrix (learning/dual_cd_svm.h): the same
// optimum (weights and primal objective within a tight relative tolerance when both solve
// tightly, any block size), identical results for any thread count, each block read once
// in the first epoch, and bad input rejected.
#include "kdes/learning/blocked_dual_cd_svm.h"

#include <gtest/gtest.h>

#include <random>

#include "kdes/learning/linear_svm.h"

using namespace kdes::learning;

namespace {

// `classes` overlapping non-negative Gaussian blobs (like EMK features after the power transform).
void blobs(int dim, int classes, int per, float sep, unsigned seed, Eigen::MatrixXf& X, std::vector<int>& y) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  Eigen::MatrixXf C(dim, classes);
  for (int i = 0; i < C.size(); ++i) C(i) = sep * g(gen);
  X.resize(dim, classes * per);
  y.clear();
  for (int j = 0; j < classes * per; ++j) {
    const int c = (j * 7 + j / 3) % classes;
    for (int r = 0; r < dim; ++r) X(r, j) = std::max(0.f, 1.f + C(r, c) + g(gen)) * 0.3f;
    y.push_back(c);
  }
}

// 1/2 |w_c|^2 + C sum_i loss(1 - y_ic w_c . x_i) for every column c of W.
Eigen::VectorXd primal(const Eigen::MatrixXd& W, const Eigen::MatrixXf& X, const std::vector<int>& y, double C,
                       bool hinge, double bias) {
  Eigen::MatrixXd Xb = X.cast<double>();
  if (bias >= 0) {
    Xb.conservativeResize(X.rows() + 1, Eigen::NoChange);
    Xb.row(X.rows()).setConstant(bias);
  }
  const Eigen::MatrixXd dv = W.transpose() * Xb;
  Eigen::VectorXd out(W.cols());
  for (Eigen::Index c = 0; c < W.cols(); ++c) {
    double loss = 0;
    for (Eigen::Index i = 0; i < X.cols(); ++i) {
      const double yi = y[static_cast<std::size_t>(i)] == c ? 1 : -1;
      const double t = std::max(0.0, 1 - yi * dv(c, i));
      loss += hinge ? t : t * t;
    }
    out(c) = 0.5 * W.col(c).squaredNorm() + C * loss;
  }
  return out;
}

double relDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

std::vector<Eigen::Index> all(const Eigen::MatrixXf& X) {
  std::vector<Eigen::Index> c(static_cast<std::size_t>(X.cols()));
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = static_cast<Eigen::Index>(i);
  return c;
}

}  // namespace

TEST(BlockedDualCD, ReachesTheInMemoryOptimumForAnyBlockSize) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(40, 4, 60, 0.6f, 5, X, y);
  for (const bool hinge : {false, true}) {
    // Hinge loss converges slowly in the primal: a looser tolerance and check.
    const double tol = hinge ? 1e-3 : 1e-5, rel_w = hinge ? 2e-2 : 2e-3, rel_obj = hinge ? 1e-3 : 1e-5,
                 rel_primal = hinge ? 5e-3 : 1e-5;
    DualCDParams p;
    p.eps = tol;
    p.hinge = hinge;
    p.order = DualCDOrder::PerClass;
    p.max_iter = 100000;
    std::vector<DualCDStats> ref_stats;
    const Eigen::MatrixXd ref = trainDualCD(X, all(X), y, 4, p, &ref_stats);
    const Eigen::VectorXd ref_primal = primal(ref, X, y, p.C, hinge, -1);
    for (const std::size_t bs : {1u, 7u, 1000u}) {
      MatrixSampleBlocks blocks(X, bs);
      std::vector<DualCDStats> st;
      BlockedDualCDStats run;
      const Eigen::MatrixXd W = trainDualCDBlocked(blocks, y, 4, p, &st, &run);
      ASSERT_EQ(W.rows(), ref.rows());
      ASSERT_EQ(W.cols(), ref.cols());
      EXPECT_LT(relDiff(W, ref), rel_w) << "hinge " << hinge << ", block size " << bs;
      const Eigen::VectorXd pr = primal(W, X, y, p.C, hinge, -1);
      for (Eigen::Index c = 0; c < pr.size(); ++c) {
        EXPECT_NEAR(pr(c), ref_primal(c), rel_primal * ref_primal(c)) << "hinge " << hinge << ", class " << c << ", block size " << bs;
        EXPECT_NEAR(st[static_cast<std::size_t>(c)].objective, ref_stats[static_cast<std::size_t>(c)].objective,
                    rel_obj * std::abs(ref_stats[static_cast<std::size_t>(c)].objective));
        EXPECT_TRUE(st[static_cast<std::size_t>(c)].converged);
      }
      EXPECT_GE(run.block_reads, blocks.blocks()) << "the first epoch reads every block";
    }
  }
}

TEST(BlockedDualCD, TwoClassesAndBiasMatchTheInMemorySolver) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(25, 2, 80, 0.5f, 9, X, y);
  DualCDParams p;
  p.eps = 1e-5;
  p.bias = 1;
  p.order = DualCDOrder::PerClass;
  p.max_iter = 100000;
  const Eigen::MatrixXd ref = trainDualCD(X, all(X), y, 2, p);
  MatrixSampleBlocks blocks(X, 33);
  const Eigen::MatrixXd W = trainDualCDBlocked(blocks, y, 2, p);
  ASSERT_EQ(W.cols(), 1);
  ASSERT_EQ(W.rows(), 26);
  EXPECT_LT(relDiff(W, ref), 2e-3);
}

TEST(BlockedDualCD, DefaultToleranceGivesTheSamePredictionsButForBorderlinePoints) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(60, 5, 50, 0.5f, 11, X, y);
  LinearSVMParams lp;
  lp.implementation = LinearImplementation::InPlaceParallel;
  LinearSVM mem(lp);
  mem.fit(X, y);
  LinearSVM ooc(lp);
  MatrixSampleBlocks blocks(X, 37);
  ooc.fitBlocks(blocks, y);
  EXPECT_EQ(ooc.params().implementation, LinearImplementation::OutOfCore);
  const auto a = mem.predict(X), b = ooc.predict(X);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  EXPECT_LE(differ, 3) << "of " << a.size();
  EXPECT_LT(relDiff(ooc.model().W, mem.model().W), 0.05);
}

TEST(BlockedDualCD, IdenticalForAnyThreadCount) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(30, 6, 40, 0.5f, 3, X, y);
  DualCDParams p;
  p.seed = 17;
  Eigen::MatrixXd first;
  for (const int threads : {1, 2, 3}) {
    p.threads = threads;
    MatrixSampleBlocks blocks(X, 25);
    const Eigen::MatrixXd W = trainDualCDBlocked(blocks, y, 6, p);
    if (threads == 1) first = W;
    else EXPECT_EQ((W - first).cwiseAbs().maxCoeff(), 0.0) << threads << " threads";
  }
  // Another seed takes another path (the orders are seeded), to the same optimum's tolerance.
  p.seed = 18;
  MatrixSampleBlocks blocks(X, 25);
  EXPECT_NE((trainDualCDBlocked(blocks, y, 6, p) - first).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BlockedDualCD, RejectsBadInput) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  blobs(5, 3, 4, 0.5f, 1, X, y);
  DualCDParams p;
  MatrixSampleBlocks blocks(X, 5);
  std::vector<int> short_y(y.begin(), y.end() - 1);
  EXPECT_THROW(trainDualCDBlocked(blocks, short_y, 3, p), std::invalid_argument);
  std::vector<int> bad_y = y;
  bad_y[0] = 3;
  EXPECT_THROW(trainDualCDBlocked(blocks, bad_y, 3, p), std::invalid_argument);
  Eigen::MatrixXf Xn = X;
  Xn(2, 3) = std::numeric_limits<float>::quiet_NaN();
  MatrixSampleBlocks nan_blocks(Xn, 5);
  EXPECT_THROW(trainDualCDBlocked(nan_blocks, y, 3, p), std::invalid_argument);
  EXPECT_THROW(MatrixSampleBlocks(X, 0), std::invalid_argument);
  EXPECT_GT(blockedDualCDStateBytes(14000, 51, 34000, false), 14000u * 51 * 8);
}
