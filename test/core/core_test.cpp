// Core maths: kernels, bases, kernel PCA (dense and Kronecker), the separable kernel map,
// the dense grid, the projection cache and seeded sampling.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>
#include <thread>

#include "kdes/core/basis.h"
#include "kdes/core/dense_grid.h"
#include "kdes/core/kernel_map.h"
#include "kdes/core/kernels.h"
#include "kdes/core/kpca.h"
#include "kdes/core/sampling.h"
#include "test_utils.h"

using namespace kdes::core;

namespace {

Eigen::MatrixXd kron(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::MatrixXd K(A.rows() * B.rows(), A.cols() * B.cols());
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    for (Eigen::Index j = 0; j < A.cols(); ++j) K.block(i * B.rows(), j * B.cols(), B.rows(), B.cols()) = A(i, j) * B;
  return K;
}

Eigen::MatrixXd gaussGram(int n, double lo, double hi, double gamma) {
  const Eigen::MatrixXd x = linspace(lo, hi, n).transpose();
  return gaussianKernel(x, x, gamma);
}

// Projector onto the row space of E (rows need not be orthonormal).
Eigen::MatrixXd rowProjector(const Eigen::MatrixXd& E) {
  return E.transpose() * (E * E.transpose()).ldlt().solve(E);
}

}  // namespace

TEST(Kernels, GaussianKernelMatchesDefinition) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(3, 5), B = Eigen::MatrixXd::Random(3, 4);
  const Eigen::MatrixXd K = gaussianKernel(A, B, 2.5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(K(i, j), std::exp(-2.5 * (A.col(i) - B.col(j)).squaredNorm()), 1e-14);
}

TEST(Basis, GridFirstAxisFastestAndJointGramIsKronecker) {
  const Eigen::VectorXd xs = linspace(-1, 1, 3), ys = linspace(0, 1, 2);
  EXPECT_DOUBLE_EQ(xs[1], 0.0);
  const Eigen::MatrixXd B = gridBasis({xs, ys});
  ASSERT_EQ(B.cols(), 6);
  EXPECT_DOUBLE_EQ(B(0, 1), 0.0);  // column 1 = (xs[1], ys[0])
  EXPECT_DOUBLE_EQ(B(1, 1), 0.0);
  EXPECT_DOUBLE_EQ(B(0, 3), -1.0);  // column 3 = (xs[0], ys[1])
  EXPECT_DOUBLE_EQ(B(1, 3), 1.0);
  // The Gram of the joint basis with a product kernel is kron(K_y, K_x).
  const Eigen::MatrixXd Kx = gaussGram(3, -1, 1, 5), Ky = gaussGram(2, 0, 1, 3);
  Eigen::MatrixXd W(2, 2);
  W << std::sqrt(5.0), 0, 0, std::sqrt(3.0);
  const Eigen::MatrixXd direct = gaussianKernel(W * B, W * B, 1.0);
  EXPECT_LT((jointGram(Kx, Ky) - direct).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((jointGram(Kx, Ky) - kron(Ky, Kx)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(DenseGrid, CentredYFastestCentres) {
  // 78 x 84 (apple_1_1_1): offsets floor(((78-16) % 8) / 2) = 3 and floor(((84-16) % 8)/2) = 2.
  const auto g = denseGrid(78, 84);
  ASSERT_EQ(g.size(), 8u * 9u);
  EXPECT_EQ(g[0].x, 3);
  EXPECT_EQ(g[0].y, 2);
  EXPECT_EQ(g[1].x, 3);  // y fastest
  EXPECT_EQ(g[1].y, 10);
  EXPECT_EQ(g[9].x, 11);
  EXPECT_FLOAT_EQ(g[0].cx, 10.5f);  // reference: 11.5 (1-based)
  EXPECT_FLOAT_EQ(g[0].cy, 9.5f);
  EXPECT_EQ(g.back().x + 16, 78 - 3);  // margin split evenly
  EXPECT_TRUE(denseGrid(15, 100).empty());
  EXPECT_EQ(denseGrid(16, 16).size(), 1u);
  EXPECT_THROW(denseGrid(10, 10, 0, 8), std::invalid_argument);
}

TEST(KernelPCA, PackageRowsAreUnitEigenvectorsOfTheCentredGram) {
  const Eigen::MatrixXd K = kron(gaussGram(5, 0, 1, 3), gaussGram(6, -1, 1, 5));
  const KernelPCAProjection p = learnKernelPCA(K, 10);
  const Eigen::Index N = K.rows();
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(N, N) - Eigen::MatrixXd::Constant(N, N, 1.0 / N);
  const Eigen::MatrixXd Kc = H * K * H;
  EXPECT_LT((p.E * p.E.transpose() - Eigen::MatrixXd::Identity(10, 10)).norm(), 1e-10);
  EXPECT_LT((p.E * Kc * p.E.transpose() - Eigen::MatrixXd(p.eigenvalues.asDiagonal())).norm(), 1e-9);
  for (int i = 1; i < 10; ++i) EXPECT_GE(p.eigenvalues[i - 1], p.eigenvalues[i]);
  EXPECT_LT((p.E * Eigen::VectorXd::Ones(N)).norm(), 1e-9);  // centred: orthogonal to the constant
  EXPECT_THROW(learnKernelPCA(K, 0), std::invalid_argument);
  EXPECT_THROW(learnKernelPCA(K, static_cast<int>(N) + 1), std::invalid_argument);
}

TEST(KernelPCA, PaperNormalisationWhitensTheGram) {
  const Eigen::MatrixXd K = kron(gaussGram(4, 0, 1, 3), gaussGram(5, -1, 1, 5));
  const KernelPCAProjection p = learnKernelPCA(K, 8, KpcaNormalization::Paper);
  EXPECT_LT((p.E * K * p.E.transpose() - Eigen::MatrixXd::Identity(8, 8)).norm(), 1e-9);
}

// The Kronecker learner must give the same spectrum and the same subspaces as the dense
// one (component by component only up to sign/rotation inside tied eigenvalues).
TEST(KernelPCA, KroneckerMatchesDenseOnSymmetricGrids) {
  const std::vector<Eigen::MatrixXd> f = {gaussGram(4, -1, 1, 5), gaussGram(3, 0, 1, 3), gaussGram(5, 0, 1, 3)};
  const Eigen::MatrixXd K = kron(f[2], kron(f[1], f[0]));
  for (auto norm : {KpcaNormalization::Package, KpcaNormalization::Paper}) {
    const KernelPCAProjection full = learnKernelPCA(K, 59, norm);
    // A cut with a clear gap, so the subspace is unique.
    int dim = 0;
    for (int d = 12; d < 40; ++d)
      if (full.eigenvalues[d - 1] - full.eigenvalues[d] > 1e-6 * full.eigenvalues[0]) {
        dim = d;
        break;
      }
    ASSERT_GT(dim, 0);
    const KernelPCAProjection dense = learnKernelPCA(K, dim, norm);
    const KernelPCAProjection kr = learnKernelPCAKronecker(f, dim, norm);
    ASSERT_TRUE(kr.kronecker);
    EXPECT_LT((dense.eigenvalues - kr.eigenvalues).cwiseAbs().maxCoeff(), 1e-10 * dense.eigenvalues[0]);
    EXPECT_LT((rowProjector(dense.E) - rowProjector(kr.E)).norm(), 1e-8);
    if (norm == KpcaNormalization::Package)
      EXPECT_LT((kr.E * kr.E.transpose() - Eigen::MatrixXd::Identity(dim, dim)).norm(), 1e-10);
    else
      EXPECT_LT((kr.E * K * kr.E.transpose() - Eigen::MatrixXd::Identity(dim, dim)).norm(), 1e-8);
    // E = coefficients * W^T with W the Kronecker eigenvectors of the support.
    Eigen::MatrixXd W(K.rows(), static_cast<Eigen::Index>(kr.kronecker->support.size()));
    for (std::size_t i = 0; i < kr.kronecker->support.size(); ++i)
      W.col(static_cast<Eigen::Index>(i)) = kr.kronecker->eigenvector(kr.kronecker->support[i]);
    EXPECT_LT((kr.kronecker->coefficients * W.transpose() - kr.E).norm(), 1e-12);
  }
}

TEST(KernelPCA, KroneckerMatchesDenseWithoutSymmetry) {
  // Random SPD factors: the constant vector mixes every eigen-coordinate (|S| = N).
  std::vector<Eigen::MatrixXd> f;
  for (int n : {3, 4}) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
    f.push_back(A * A.transpose() + Eigen::MatrixXd::Identity(n, n));
  }
  const Eigen::MatrixXd K = kron(f[1], f[0]);
  const KernelPCAProjection dense = learnKernelPCA(K, 5);
  const KernelPCAProjection kr = learnKernelPCAKronecker(f, 5);
  EXPECT_LT((dense.eigenvalues - kr.eigenvalues).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((rowProjector(dense.E) - rowProjector(kr.E)).norm(), 1e-8);
  EXPECT_THROW(learnKernelPCAKronecker({}, 1), std::invalid_argument);
  EXPECT_THROW(learnKernelPCAKronecker(f, 13), std::invalid_argument);
  EXPECT_THROW(learnKernelPCAKronecker({Eigen::MatrixXd(2, 3)}, 1), std::invalid_argument);
}

TEST(KernelPCA, CacheBuildsOncePerKeyAcrossThreads) {
  std::atomic<int> builds{0};
  const auto build = [&] {
    ++builds;
    return learnKernelPCA(gaussGram(6, 0, 1, 3), 3);
  };
  std::vector<std::thread> th;
  std::vector<std::shared_ptr<const KernelPCAProjection>> got(8);
  for (int i = 0; i < 8; ++i) th.emplace_back([&, i] { got[i] = cachedProjection("test:cache:once", build); });
  for (auto& t : th) t.join();
  EXPECT_EQ(builds.load(), 1);
  for (const auto& g : got) EXPECT_EQ(g.get(), got[0].get());
  cachedProjection("test:cache:other", build);
  EXPECT_EQ(builds.load(), 2);
}

// The separable map against the obvious quadruple loop over pixels and basis elements.
TEST(KernelMap, SeparableMapEqualsDirectSum) {
  const int W = 37, H = 29, ps = 16, nt = 3;
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(nt, W * H);
  const auto patches = denseGrid(W, H, ps, 8);
  const Eigen::VectorXd s = linspace(0, 1, 5);
  const Eigen::MatrixXd Ky = spatialKernel1D(ps, s, 3.0), Kx = spatialKernel1D(ps, linspace(0, 1, 4), 2.0);
  EXPECT_NEAR(Ky(4, 1), std::exp(-3.0 * (4.0 / 16 - 0.25) * (4.0 / 16 - 0.25)), 1e-15);
  Eigen::MatrixXd maps;
  patchKernelMaps<double>(A, W, H, patches, ps, Ky, Kx, maps);
  ASSERT_EQ(maps.rows(), nt * 5 * 4);
  ASSERT_EQ(maps.cols(), static_cast<Eigen::Index>(patches.size()));
  double err = 0;
  for (std::size_t p = 0; p < patches.size(); ++p)
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 5; ++a)
        for (int t = 0; t < nt; ++t) {
          double r = 0;
          for (int i = 0; i < ps; ++i)
            for (int c = 0; c < ps; ++c) {
              const double vi = static_cast<double>(i) / ps - s[a], vc = static_cast<double>(c) / ps - linspace(0, 1, 4)[b];
              r += A(t, (patches[p].y + i) + H * (patches[p].x + c)) * std::exp(-3.0 * vi * vi) * std::exp(-2.0 * vc * vc);
            }
          err = std::max(err, std::abs(r - maps(t + nt * (a + 5 * b), static_cast<Eigen::Index>(p))));
        }
  EXPECT_LT(err, 1e-12);
  Eigen::MatrixXf mf;
  patchKernelMaps<float>(A.cast<float>(), W, H, patches, ps, Ky.cast<float>(), Kx.cast<float>(), mf);
  EXPECT_LT((mf.cast<double>() - maps).cwiseAbs().maxCoeff(), 1e-4);
  std::vector<GridPatch> bad = {{30, 0, 0, 0}};
  EXPECT_THROW(patchKernelMaps<double>(A, W, H, bad, ps, Ky, Kx, maps), std::invalid_argument);
}

TEST(Sampling, DeterministicDistinctSorted) {
  const auto a = sampleWithoutReplacement(1000, 50, 7), b = sampleWithoutReplacement(1000, 50, 7);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, sampleWithoutReplacement(1000, 50, 8));
  EXPECT_EQ(std::set<int>(a.begin(), a.end()).size(), 50u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(sampleWithoutReplacement(5, 9, 1).size(), 5u);
  EXPECT_TRUE(sampleWithoutReplacement(5, 0, 1).empty());
  EXPECT_NE(deriveSeed(1, 0), deriveSeed(1, 1));
  SeededRng r(3);
  std::vector<int> hist(7, 0);
  for (int i = 0; i < 70000; ++i) ++hist[r.below(7)];
  for (int h : hist) EXPECT_NEAR(h, 10000, 500);
  const double u = SeededRng(11).uniform();
  EXPECT_GE(u, 0.0);
  EXPECT_LT(u, 1.0);
}

// The two modes against textbook forms of their algorithms on the same generator: the
// Sorted mode is the partial Fisher-Yates shuffle of a fresh identity array, then sorted;
// the Floyd mode is Floyd's algorithm with a std::set, in generation order. One sampler
// per mode is reused across calls of every size, so leftover workspace would show.
namespace {

std::vector<int> shuffleReference(int n, int k, std::uint64_t seed) {
  std::vector<int> idx(static_cast<std::size_t>(std::max(n, 0)));
  for (int v = 0; v < n; ++v) idx[static_cast<std::size_t>(v)] = v;
  if (k >= n) return idx;
  if (k <= 0) return {};
  SeededRng rng(seed);
  for (int i = 0; i < k; ++i)
    std::swap(idx[static_cast<std::size_t>(i)],
              idx[static_cast<std::size_t>(i + static_cast<int>(rng.below(static_cast<std::uint64_t>(n - i))))]);
  idx.resize(static_cast<std::size_t>(k));
  std::sort(idx.begin(), idx.end());
  return idx;
}

std::vector<int> floydReference(int n, int k, std::uint64_t seed) {
  std::vector<int> out;
  if (n <= 0 || k <= 0) return out;
  if (k >= n) {
    for (int v = 0; v < n; ++v) out.push_back(v);
    return out;
  }
  SeededRng rng(seed);
  std::set<int> seen;
  for (int j = n - k; j < n; ++j) {
    int t = static_cast<int>(rng.below(static_cast<std::uint64_t>(j) + 1));
    if (seen.count(t)) t = j;
    seen.insert(t);
    out.push_back(t);
  }
  return out;
}

}  // namespace

TEST(Sampling, ModesDrawTheTextbookSamplesAcrossReuse) {
  IndexSampler sorted(SampleMode::Sorted), floyd(SampleMode::Floyd);
  std::vector<int> out;
  SeededRng sizes(5);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = static_cast<int>(sizes.below(3000)) - 2, k = static_cast<int>(sizes.below(400)) - 5;
    const std::uint64_t seed = deriveSeed(77, static_cast<std::uint64_t>(trial));
    sorted.sample(n, k, seed, out);
    EXPECT_EQ(out, shuffleReference(n, k, seed)) << "sorted n " << n << " k " << k;
    EXPECT_EQ(sampleWithoutReplacement(n, k, seed), out);
    floyd.sample(n, k, seed, out);
    EXPECT_EQ(out, floydReference(n, k, seed)) << "floyd n " << n << " k " << k;
    EXPECT_EQ(sampleWithoutReplacement(n, k, seed, SampleMode::Floyd), out);
  }
  // The modes are different algorithms: the same seed gives another set.
  std::vector<int> f = sampleWithoutReplacement(1000, 50, 3, SampleMode::Floyd);
  std::sort(f.begin(), f.end());
  EXPECT_NE(f, sampleWithoutReplacement(1000, 50, 3));
}
