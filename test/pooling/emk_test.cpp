// EMK pooling against its definition: Nystrom approximation of the mean match kernel,
// pyramid cells, level weights, the strongest-per-word step, robustness.
#include "kdes/pooling/emk.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "kdes/pooling/emk_defaults.h"
#include "test_utils.h"

using kdes::LocalDescriptors;
using kdes::pooling::EMK;
using kdes::pooling::EMKParams;

namespace {

Eigen::MatrixXf randomMatrix(int rows, int cols, unsigned seed, float scale = 1.f) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(0.f, scale);
  Eigen::MatrixXf m(rows, cols);
  for (int i = 0; i < m.size(); ++i) m(i) = u(gen);
  return m;
}

LocalDescriptors randomFrame(int dim, int n, unsigned seed, int W = 80, int H = 60,
                             float scale = 1.f) {
  LocalDescriptors d;
  d.values = randomMatrix(dim, n, seed, scale);
  std::mt19937 gen(seed + 1000);
  std::uniform_real_distribution<float> ux(0.f, static_cast<float>(W)),
      uy(0.f, static_cast<float>(H));
  d.positions.resize(2, n);
  for (int j = 0; j < n; ++j) d.positions.col(j) << ux(gen), uy(gen);
  d.image_width = W;
  d.image_height = H;
  return d;
}

// k(a, b) = exp(-gamma ||a - b||^2) in double, the obvious way.
Eigen::MatrixXd kernel(const Eigen::MatrixXf& A, const Eigen::MatrixXf& B, double gamma) {
  Eigen::MatrixXd K(A.cols(), B.cols());
  for (int i = 0; i < A.cols(); ++i)
    for (int j = 0; j < B.cols(); ++j)
      K(i, j) =
          std::exp(-gamma * (A.col(i).cast<double>() - B.col(j).cast<double>()).squaredNorm());
  return K;
}

double meanMatchKernel(const Eigen::MatrixXf& X, const Eigen::MatrixXf& Y, double gamma) {
  return kernel(X, Y, gamma).mean();
}

// Nystrom approximation kbar_X^T inv(K_B + ridge I) kbar_Y, computed directly.
double nystrom(const Eigen::MatrixXf& X, const Eigen::MatrixXf& Y, const Eigen::MatrixXf& words,
               double gamma, double ridge) {
  Eigen::MatrixXd KB = kernel(words, words, gamma);
  KB.diagonal().array() += ridge;
  const Eigen::VectorXd kx = kernel(words, X, gamma).rowwise().mean();
  const Eigen::VectorXd ky = kernel(words, Y, gamma).rowwise().mean();
  return kx.dot(KB.fullPivLu().solve(ky));
}

EMKParams plainParams(double gamma, std::vector<int> levels = {1}) {
  EMKParams p;
  p.gamma = gamma;
  p.pyramid_levels = std::move(levels);
  p.strongest_per_word = false;
  return p;
}

}  // namespace

TEST(EMK, GIsUpperCholeskyFactorOfInverseGram) {
  const Eigen::MatrixXf words = randomMatrix(6, 30, 1, 2.f);
  const double gamma = 0.7, ridge = 1e-6;
  const Eigen::MatrixXd G = kdes::pooling::emkProjection(words, gamma, ridge);
  Eigen::MatrixXd KB = kernel(words, words, gamma);
  KB.diagonal().array() += ridge;
  const Eigen::MatrixXd inv = KB.inverse();
  EXPECT_TRUE(G.isUpperTriangular(0.0));
  EXPECT_LT((G.transpose() * G - inv).norm() / inv.norm(), 1e-8);
  EXPECT_TRUE((G.diagonal().array() > 0).all());  // the Cholesky factor, not another square root
}

TEST(EMK, InnerProductsEqualNystromApproximation) {
  const double gamma = 0.5;
  const Eigen::MatrixXf words = randomMatrix(5, 25, 2, 2.f);
  EMK emk(plainParams(gamma));
  emk.fit(words);
  for (unsigned s = 0; s < 4; ++s) {
    const LocalDescriptors X = randomFrame(5, 40, 10 + s, 80, 60, 2.f);
    const LocalDescriptors Y = randomFrame(5, 31, 20 + s, 50, 70, 2.f);
    const double got = emk.pool(X).cast<double>().dot(emk.pool(Y).cast<double>());
    const double want = nystrom(X.values, Y.values, words, gamma, 1e-6);
    EXPECT_NEAR(got, want, 1e-4 * std::abs(want)) << "pair " << s;
  }
}

TEST(EMK, WordsEqualToAllDescriptorsGiveTheExactMeanMatchKernel) {
  const double gamma = 1.0;
  const LocalDescriptors X = randomFrame(5, 30, 3, 80, 60, 3.f);
  const LocalDescriptors Y = randomFrame(5, 25, 4, 80, 60, 3.f);
  Eigen::MatrixXf words(5, 55);
  words << X.values, Y.values;
  EMK emk(plainParams(gamma));
  emk.fit(words);
  const Eigen::VectorXd fx = emk.pool(X).cast<double>(), fy = emk.pool(Y).cast<double>();
  const double kxy = meanMatchKernel(X.values, Y.values, gamma);
  const double kxx = meanMatchKernel(X.values, X.values, gamma);
  EXPECT_NEAR(fx.dot(fy), kxy, 1e-4 * kxx);
  EXPECT_NEAR(fx.dot(fx), kxx, 1e-4 * kxx);
  EXPECT_NEAR(fy.dot(fy), meanMatchKernel(Y.values, Y.values, gamma), 1e-4 * kxx);
  // And it is a real approximation when the words are fewer (not trivially equal).
  EMK small(plainParams(gamma));
  small.fit(words.leftCols(10));
  EXPECT_GT(std::abs(small.pool(X).cast<double>().dot(small.pool(Y).cast<double>()) - kxy),
            1e-3 * kxx);
}

TEST(EMK, LevelWeightsAreInverseSquaresNormalised) {
  const auto w = EMK::levelWeights({1, 2, 3});
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(w[0], 0.7347, 1e-4);
  EXPECT_NEAR(w[1], 0.1837, 1e-4);
  EXPECT_NEAR(w[2], 0.0816, 1e-4);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12);
  EXPECT_NEAR(w[0] / w[2], 9.0, 1e-12);
  const auto w2 = EMK::levelWeights({2});
  EXPECT_DOUBLE_EQ(w2[0], 1.0);
}

TEST(EMK, CellAssignmentAtBoundariesAndEdges) {
  // W = 90, p = 3: column k holds x + 1 (the package's 1-based position) in (30 k, 30 (k + 1)];
  // inner boundaries go left, the far edge is clamped into the last column.
  EXPECT_EQ(EMK::cellIndex(0.0, 0.0, 90, 60, 3), 0);
  EXPECT_EQ(EMK::cellIndex(28.5, 0.0, 90, 60, 3), 0);
  EXPECT_EQ(EMK::cellIndex(29.0, 0.0, 90, 60, 3), 0);   // 1-based 30: on the boundary, left
  EXPECT_EQ(EMK::cellIndex(29.5, 0.0, 90, 60, 3), 1);   // a floor(x p / W) rule says 0
  EXPECT_EQ(EMK::cellIndex(59.0, 0.0, 90, 60, 3), 1);
  EXPECT_EQ(EMK::cellIndex(59.25, 0.0, 90, 60, 3), 2);
  EXPECT_EQ(EMK::cellIndex(89.0, 0.0, 90, 60, 3), 2);   // the last pixel
  EXPECT_EQ(EMK::cellIndex(89.5, 0.0, 90, 60, 3), 2);   // its + 0.5 centre: package column 4, clamped
  EXPECT_EQ(EMK::cellIndex(-0.5, -3.0, 90, 60, 3), 0);  // before the start
  // Rows: H = 60, row-major cell = row * p + column.
  EXPECT_EQ(EMK::cellIndex(0.0, 19.0, 90, 60, 3), 0);
  EXPECT_EQ(EMK::cellIndex(0.0, 19.5, 90, 60, 3), 3);
  EXPECT_EQ(EMK::cellIndex(45.0, 40.0, 90, 60, 3), 7);
  EXPECT_EQ(EMK::cellIndex(90.0, 60.0, 90, 60, 3), 8);
  EXPECT_EQ(EMK::cellIndex(44.0, 29.0, 90, 60, 2), 0);
  EXPECT_EQ(EMK::cellIndex(44.5, 29.5, 90, 60, 2), 3);
  EXPECT_EQ(EMK::cellIndex(12.0, 50.0, 90, 60, 1), 0);
}

TEST(EMK, CellAssignmentIsThePackagesOnItsOwnPositions) {
  // cksvd_emk: xgrid = ceil(x / (W / p)), ygrid likewise, cell (ygrid - 1) p + xgrid, with the
  // package's 1-based positions: image patches at 1-based top-left + 7.5, cloud keypoints at
  // grid + 19.5 = 1-based reference pixel + 0.5. kdes passes 0-based positions (patch
  // top-left + 7.5, reference pixel + 0.5), i.e. the package's minus 1. Every in-range
  // package cell must be reproduced; the far-edge column/row p + 1 is clamped to p.
  long compared = 0, clamped = 0;
  for (int W = 41; W <= 140; W += 3)
    for (int H = 40; H <= 120; H += 7)
      for (int p = 1; p <= 3; ++p)
        for (double x0 = 0.5; x0 <= W - 0.5; x0 += 1.0)
          for (double y0 : {0.5, 7.5, H / 2.0 - 0.5, H - 1.5, H - 0.5}) {
            const double x1 = x0 + 1, y1 = y0 + 1;  // the package's positions
            const int xg = static_cast<int>(std::ceil(x1 / (static_cast<double>(W) / p)));
            const int yg = static_cast<int>(std::ceil(y1 / (static_cast<double>(H) / p)));
            const int want = (std::min(yg, p) - 1) * p + std::min(xg, p) - 1;
            EXPECT_EQ(EMK::cellIndex(x0, y0, W, H, p), want) << W << "x" << H << " p " << p << " at " << x0 << ", " << y0;
            if (xg > p || yg > p) ++clamped;
            ++compared;
          }
  EXPECT_GT(compared, 10000);
  EXPECT_GT(clamped, 0);  // the edge case was exercised
}

TEST(EMK, PyramidCellsAreSubsetPoolsWithLevelWeightsAndEmptyCellsAreZero) {
  const double gamma = 0.5;
  const Eigen::MatrixXf words = randomMatrix(4, 12, 5, 2.f);
  EMK pyr(plainParams(gamma, {1, 2, 3}));
  pyr.fit(words);
  EMK flat(plainParams(gamma, {1}));
  flat.fit(words);
  ASSERT_EQ(pyr.numCells(), 14);
  ASSERT_EQ(pyr.featureDim(), 14 * 12);

  // All descriptors in the top-left 2x2 cell, which at level 3 splits into cells 0, 1, 3, 4.
  LocalDescriptors d = randomFrame(4, 20, 6, 90, 60, 2.f);
  for (int j = 0; j < 20; ++j) d.positions.col(j) << (j % 2 ? 10.f : 35.f), (j % 3 ? 5.f : 25.f);
  const Eigen::VectorXf f = pyr.pool(d);
  const auto w = EMK::levelWeights({1, 2, 3});
  const int K = 12;
  auto cell = [&](int c) { return f.segment(c * K, K); };
  const Eigen::VectorXf whole = flat.pool(d);
  EXPECT_LT((cell(0) - static_cast<float>(w[0]) * whole).norm(), 1e-5 * whole.norm());
  EXPECT_LT((cell(1) - static_cast<float>(w[1]) * whole).norm(), 1e-5 * whole.norm());
  for (int c : {2, 3, 4}) EXPECT_EQ(cell(c).norm(), 0.f) << "level-2 cell " << c - 1;
  // Level 3: cell (row r, col c) holds the descriptors with those positions.
  for (int c3 = 0; c3 < 9; ++c3) {
    LocalDescriptors sub;
    std::vector<int> idx;
    for (int j = 0; j < 20; ++j)
      if (EMK::cellIndex(d.positions(0, j), d.positions(1, j), 90, 60, 3) == c3) idx.push_back(j);
    const Eigen::VectorXf got = cell(5 + c3);
    if (idx.empty()) {
      EXPECT_EQ(got.norm(), 0.f) << "level-3 cell " << c3;
      continue;
    }
    sub.values.resize(4, static_cast<int>(idx.size()));
    sub.positions.resize(2, static_cast<int>(idx.size()));
    for (std::size_t i = 0; i < idx.size(); ++i) {
      sub.values.col(static_cast<int>(i)) = d.values.col(idx[i]);
      sub.positions.col(static_cast<int>(i)) = d.positions.col(idx[i]);
    }
    sub.image_width = 90;
    sub.image_height = 60;
    const Eigen::VectorXf want = static_cast<float>(w[2]) * flat.pool(sub);
    EXPECT_LT((got - want).norm(), 1e-5 * want.norm()) << "level-3 cell " << c3;
  }
  EXPECT_GT(cell(5).norm(), 0.f);
  EXPECT_GT(cell(9).norm(), 0.f);
  EXPECT_EQ(cell(5 + 2).norm(), 0.f);
  EXPECT_EQ(cell(5 + 8).norm(), 0.f);
}

TEST(EMK, StrongestPerWordKeepsOneDescriptorPerBestWord) {
  const double gamma = 0.8;
  const Eigen::MatrixXf words = randomMatrix(3, 6, 7, 2.f);
  EMKParams p = plainParams(gamma, {1});
  p.strongest_per_word = true;
  EMK strong(p);
  strong.fit(words);
  EMK plain(plainParams(gamma, {1}));
  plain.fit(words);
  const LocalDescriptors d = randomFrame(3, 40, 8, 50, 50, 2.f);
  // Reference selection, the obvious way.
  const Eigen::MatrixXd k = kernel(words, d.values, gamma);  // K x N
  std::vector<int> keep(6, -1);
  for (int j = 0; j < 40; ++j) {
    Eigen::Index w;
    const double v = k.col(j).maxCoeff(&w);
    if (keep[w] < 0 || v > k(w, keep[w])) keep[w] = j;
  }
  LocalDescriptors sub;
  std::vector<int> kept;
  for (int w = 0; w < 6; ++w)
    if (keep[w] >= 0) kept.push_back(keep[w]);
  ASSERT_GE(kept.size(), 2u);
  ASSERT_LT(kept.size(), 40u);
  sub.values.resize(3, static_cast<int>(kept.size()));
  sub.positions.resize(2, static_cast<int>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) {
    sub.values.col(static_cast<int>(i)) = d.values.col(kept[i]);
    sub.positions.col(static_cast<int>(i)) = d.positions.col(kept[i]);
  }
  sub.image_width = sub.image_height = 50;
  const Eigen::VectorXf got = strong.pool(d), want = plain.pool(sub);
  EXPECT_LT((got - want).norm(), 1e-5 * want.norm());
  EXPECT_GT((got - plain.pool(d)).norm(), 1e-3 * want.norm());  // the step does something
}

TEST(EMK, NonFiniteDescriptorsAreIgnoredAndEmptyFramesGiveZeros) {
  EMK emk(plainParams(0.5, {1, 2}));
  emk.fit(randomMatrix(4, 10, 9));
  LocalDescriptors d = randomFrame(4, 15, 10);
  const Eigen::VectorXf clean = emk.pool(d);
  LocalDescriptors dirty = d;
  dirty.values.conservativeResize(4, 17);
  dirty.positions.conservativeResize(2, 17);
  dirty.values.col(15).setConstant(std::numeric_limits<float>::quiet_NaN());
  dirty.positions.col(15) << 3.f, 3.f;
  dirty.values.col(16).setConstant(0.5f);
  dirty.positions.col(16) << std::numeric_limits<float>::quiet_NaN(), 2.f;
  EXPECT_EQ(emk.pool(dirty), clean);
  LocalDescriptors empty;
  empty.values.resize(4, 0);
  const Eigen::VectorXf z = emk.pool(empty);
  EXPECT_EQ(z.size(), emk.featureDim());
  EXPECT_EQ(z.norm(), 0.f);
}

TEST(EMK, BadInputFailsClearly) {
  EXPECT_THROW(EMK(EMKParams{}), std::invalid_argument);  // gamma 0
  EMK emk(plainParams(0.5));
  EXPECT_THROW(emk.pool(randomFrame(4, 5, 1)), std::logic_error);  // not fitted
  emk.fit(randomMatrix(4, 8, 2));
  try {
    emk.pool(randomFrame(5, 5, 1));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dimension 5"), std::string::npos) << e.what();
  }
  LocalDescriptors nosize = randomFrame(4, 5, 1);
  nosize.image_width = 0;
  EXPECT_THROW(emk.pool(nosize), std::invalid_argument);
  kdes::pooling::EMKModel m = emk.model();
  EMK other(plainParams(0.25));
  EXPECT_THROW(other.setModel(m), std::invalid_argument);  // gamma mismatch
}

TEST(EMK, PoolManyIsIdenticalForAnyThreadCount) {
  EMKParams p;
  p.gamma = kdes::pooling::kEmkGammaGradient;
  EMK emk(p);
  emk.fit(randomMatrix(50, 120, 11, 5.f));
  std::vector<LocalDescriptors> frames;
  for (unsigned i = 0; i < 12; ++i)
    frames.push_back(randomFrame(50, 30 + 7 * static_cast<int>(i), 100 + i, 90, 70, 5.f));
  const Eigen::MatrixXf a = emk.poolMany(frames, 1);
  const Eigen::MatrixXf b = emk.poolMany(frames, 2);
  const Eigen::MatrixXf c = emk.poolMany(frames, 3);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  EXPECT_EQ(a.col(4), emk.pool(frames[4]));
}

TEST(EMK, PackageGammasAreDocumentedDefaults) {
  using namespace kdes::pooling;
  EXPECT_EQ(packageEmkGamma("depth_gradient"), 0.001);
  EXPECT_EQ(packageEmkGamma("rgb_gradient"), 0.001);
  EXPECT_EQ(packageEmkGamma("depth_lbp"), 0.1);
  EXPECT_EQ(packageEmkGamma("spin"), 0.1);
  EXPECT_EQ(packageEmkGamma("size"), 1.0);
  EXPECT_EQ(packageEmkGamma("rgb_lbp"), 0.01);
  EXPECT_EQ(packageEmkGamma("color"), 0.01);
  EXPECT_THROW(packageEmkGamma("sift"), std::invalid_argument);
}

TEST(PowerTransform, IsSignedPower) {
  Eigen::MatrixXf x(1, 4);
  x << -8.f, 0.f, 1.f, 32.f;
  const Eigen::MatrixXf y = kdes::pooling::powerTransform(x, 0.3);
  EXPECT_NEAR(y(0), -std::pow(8.0, 0.3), 1e-6);
  EXPECT_EQ(y(1), 0.f);
  EXPECT_EQ(y(2), 1.f);
  EXPECT_NEAR(y(3), std::pow(32.0, 0.3), 1e-5);
}

TEST(EMK, WordKernelsAreAccurateForDescriptorsFarFromTheOrigin) {
  // Size descriptors (issue 19): ||x||^2 about 10, every descriptor within about 1e-2 of
  // its words, a nearly singular word Gram matrix (G entries near 1000). Forming
  // ||x - b||^2 = ||x||^2 + ||b||^2 - 2 x.b in float cancels to about 1e-6, which G and
  // the power transform turn into noise of the order of the signal (on the depth-only
  // sample: 50 % -> 39 % category accuracy for size). The word kernels must match the
  // package's double-precision computation.
  const int dim = 50, K = 300, n = 120;
  std::mt19937 gen(19);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::VectorXd c(dim);
  for (int i = 0; i < dim; ++i) c[i] = nd(gen);
  c *= std::sqrt(10.0) / c.norm();
  // A smooth 3-parameter family (size descriptors have few degrees of freedom).
  Eigen::MatrixXd basis(dim, 3);
  for (int i = 0; i < basis.size(); ++i) basis(i) = nd(gen);
  auto sample = [&](int cols, double spread) {
    Eigen::MatrixXf M(dim, cols);
    for (int j = 0; j < cols; ++j) {
      Eigen::Vector3d t(nd(gen), nd(gen), nd(gen));
      M.col(j) = (c + spread * basis * t).cast<float>();
    }
    return M;
  };
  const Eigen::MatrixXf words = sample(K, 0.02);
  LocalDescriptors d;
  d.values = sample(n, 0.02);
  d.positions = Eigen::MatrixXf::Constant(2, n, 3.5f);
  d.image_width = d.image_height = 20;
  EMK emk(plainParams(1.0, {1}));
  emk.fit(words);
  ASSERT_GT(emk.model().G.cwiseAbs().maxCoeff(), 100.f) << "the test needs an ill-conditioned word Gram matrix";
  const Eigen::MatrixXd G = kdes::pooling::emkProjection(words, 1.0, 1e-6);
  const Eigen::VectorXd want = G * kernel(words, d.values, 1.0).rowwise().mean();
  const Eigen::VectorXd got = emk.pool(d).cast<double>();
  // The word kernels against the double computation: float distances were off by 1e-5
  // here (the fix: 7e-8).
  const Eigen::MatrixXd kw = kernel(words, d.values, 1.0);
  EXPECT_LT((emk.wordKernels(d.values).cast<double>() - kw).cwiseAbs().maxCoeff(), 1e-6);
  // The pooled feature: only G's rounding to float (stored so) remains, 1.2e-3 here;
  // float distances and a float G product gave 9.4e-3.
  EXPECT_LT((got - want).norm() / want.norm(), 2e-3);
}
