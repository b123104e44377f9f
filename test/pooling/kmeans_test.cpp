// k-means codebooks: Lloyd's objective never increases, results depend only on the seed
// (never on the thread count), clusters are found, bad input fails clearly.
#include "kdes/pooling/kmeans.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "kdes/core/sampling.h"
#include "test_utils.h"

using kdes::pooling::EmptyWordRule;
using kdes::pooling::KMeans;
using kdes::pooling::KMeansInit;
using kdes::pooling::KMeansParams;

namespace {

// `blobs` Gaussian blobs of `per` points each in `dim` dims, blob centres 10 apart.
Eigen::MatrixXf blobData(int dim, int blobs, int per, unsigned seed,
                         Eigen::MatrixXf* centres = nullptr) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> noise(0.f, 0.5f);
  std::uniform_real_distribution<float> u(-30.f, 30.f);
  Eigen::MatrixXf C(dim, blobs);
  for (int i = 0; i < C.size(); ++i) C(i) = u(gen);
  Eigen::MatrixXf X(dim, blobs * per);
  for (int b = 0; b < blobs; ++b)
    for (int j = 0; j < per; ++j)
      for (int r = 0; r < dim; ++r) X(r, b * per + j) = C(r, b) + noise(gen);
  if (centres) *centres = C;
  return X;
}

Eigen::MatrixXf uniformData(int dim, int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Eigen::MatrixXf X(dim, n);
  for (int i = 0; i < X.size(); ++i) X(i) = u(gen);
  return X;
}

}  // namespace

TEST(KMeans, ObjectiveNeverIncreases) {
  const Eigen::MatrixXf X = uniformData(8, 3000, 1);
  for (KMeansInit init : {KMeansInit::RandomSamples, KMeansInit::KMeansPlusPlus}) {
    KMeansParams p;
    p.num_words = 40;
    p.max_iterations = 30;
    p.init = init;
    p.seed = 5;
    const auto r = KMeans(p).fit(X);
    ASSERT_GE(r.objective.size(), 3u);
    EXPECT_EQ(r.objective.size(), static_cast<std::size_t>(r.iterations) + 1);
    for (std::size_t i = 1; i < r.objective.size(); ++i)
      EXPECT_LE(r.objective[i], r.objective[i - 1] * (1 + 1e-7)) << "iteration " << i;
    EXPECT_LT(r.objective.back(), 0.8 * r.objective.front());  // it actually improves
    // Assignments are to the nearest centre, and the objective is their distances.
    const auto a = kdes::pooling::assignToNearest(X, r.centers, 1);
    EXPECT_EQ(a, r.assignments);
    double J = 0;
    for (int i = 0; i < X.cols(); ++i)
      J += (X.col(i).cast<double>() - r.centers.col(a[i]).cast<double>()).squaredNorm();
    EXPECT_NEAR(J, r.objective.back(), 1e-9 * J);
  }
}

TEST(KMeans, FindsSeparatedClusters) {
  Eigen::MatrixXf C;
  const Eigen::MatrixXf X = blobData(5, 6, 200, 2, &C);
  KMeansParams p;
  p.num_words = 6;
  p.init = KMeansInit::KMeansPlusPlus;
  p.seed = 3;
  const auto r = KMeans(p).fit(X);
  EXPECT_TRUE(r.converged);
  for (int b = 0; b < 6; ++b) {
    double best = 1e30;
    for (int k = 0; k < 6; ++k) best = std::min<double>(best, (r.centers.col(k) - C.col(b)).norm());
    EXPECT_LT(best, 0.2) << "blob " << b;
  }
}

TEST(KMeans, DeterministicFromTheSeed) {
  const Eigen::MatrixXf X = uniformData(6, 2000, 4);
  KMeansParams p;
  p.num_words = 25;
  p.max_iterations = 10;
  p.seed = 11;
  const auto a = KMeans(p).fit(X);
  const auto b = KMeans(p).fit(X);
  EXPECT_EQ(a.centers, b.centers);
  EXPECT_EQ(a.objective, b.objective);
  p.seed = 12;
  const auto c = KMeans(p).fit(X);
  EXPECT_NE(a.centers, c.centers);
}

TEST(KMeans, IdenticalForAnyThreadCount) {
  // More samples than one assignment block (1024) so the parallel loops really split.
  const Eigen::MatrixXf X = uniformData(16, 5000, 6);
  for (KMeansInit init : {KMeansInit::RandomSamples, KMeansInit::KMeansPlusPlus}) {
    KMeansParams p;
    p.num_words = 64;
    p.max_iterations = 8;
    p.init = init;
    p.seed = 9;
    p.num_threads = 1;
    const auto one = KMeans(p).fit(X);
    p.num_threads = 2;
    const auto two = KMeans(p).fit(X);
    p.num_threads = 3;
    const auto three = KMeans(p).fit(X);
    EXPECT_EQ(one.centers, two.centers);
    EXPECT_EQ(one.centers, three.centers);
    EXPECT_EQ(one.objective, two.objective);
    EXPECT_EQ(one.assignments, three.assignments);
  }
}

TEST(KMeans, EmptyClustersAreReseededOnFarthestSamples) {
  // 3 distinct points (each repeated) and 2 words initialised on the same point: one word
  // must go empty, and re-seeding it on the farthest sample lets it capture a point.
  Eigen::MatrixXf X(2, 9);
  X << 0, 0, 0, 10, 10, 10, 0, 0, 0,  //
      0, 0, 0, 0, 0, 0, 10, 10, 10;
  KMeansParams p;
  p.num_words = 3;
  p.max_iterations = 10;
  p.empty_words = EmptyWordRule::MoveToFarthest;
  // Find a seed whose random initial words include a duplicate (two equal samples).
  bool found = false;
  for (std::uint64_t seed = 0; seed < 200 && !found; ++seed) {
    p.seed = seed;
    const auto r = KMeans(p).fit(X);
    if (r.empty_cluster_moves == 0) continue;
    found = true;
    EXPECT_TRUE(r.centers.allFinite());
    EXPECT_NEAR(r.objective.back(), 0.0, 1e-9);  // every point has its own word in the end
    EXPECT_GT(r.objective.front(), 0.0);
  }
  EXPECT_TRUE(found) << "no seed produced an empty cluster";
}

// The package's kmeans_bo, written out slowly: K distinct random samples as the start (the
// same draw as kdes's), then exactly `iterations` Lloyd steps in double; a word without
// samples keeps its centre; ties go to the lowest word (Octave's min).
Eigen::MatrixXd packageKmeansBo(const Eigen::MatrixXf& X, int K, int iterations, std::uint64_t seed,
                                std::vector<int>& group) {
  const std::vector<int> start = kdes::core::sampleWithoutReplacement(static_cast<int>(X.cols()), K, seed);
  const Eigen::MatrixXd Xd = X.cast<double>();
  Eigen::MatrixXd C(X.rows(), K);
  for (int k = 0; k < K; ++k) C.col(k) = Xd.col(start[k]);
  group.assign(static_cast<std::size_t>(X.cols()), 0);
  for (int it = 0; it < iterations; ++it) {
    for (Eigen::Index i = 0; i < X.cols(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < K; ++k) {
        const double d = (Xd.col(i) - C.col(k)).squaredNorm();
        if (d < best) best = d, group[i] = k;
      }
    }
    for (int k = 0; k < K; ++k) {
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(X.rows());
      int n = 0;
      for (Eigen::Index i = 0; i < X.cols(); ++i)
        if (group[i] == k) sum += Xd.col(i), ++n;
      if (n > 0) C.col(k) = sum / n;
    }
  }
  return C;
}

TEST(KMeans, KeepCentreRuleIsThePackagesKmeansBo) {
  // 40 distinct points, each 8 times: 30 random starting words almost surely include
  // equal samples, so some words are empty from the first step on.
  const Eigen::MatrixXf distinct = uniformData(6, 40, 11);
  Eigen::MatrixXf X(6, 320);
  for (int i = 0; i < 320; ++i) X.col(i) = distinct.col((i * 7) % 40);
  int checked_with_empty = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    KMeansParams p;
    p.num_words = 30;
    p.max_iterations = 50;
    p.seed = seed;
    p.num_threads = 2;
    ASSERT_EQ(p.empty_words, EmptyWordRule::KeepCentre);  // the package's rule is the default
    const auto r = KMeans(p).fit(X);
    std::vector<int> group;
    const Eigen::MatrixXd ref = packageKmeansBo(X, 30, 50, seed, group);
    EXPECT_LT((r.centers.cast<double>() - ref).cwiseAbs().maxCoeff(), 1e-5) << "seed " << seed;
    EXPECT_EQ(r.assignments, group) << "seed " << seed;
    if (r.empty_cluster_moves > 0) ++checked_with_empty;
    // The other rule moves those words onto points, so it ends with a smaller objective.
    p.empty_words = EmptyWordRule::MoveToFarthest;
    const auto moved = KMeans(p).fit(X);
    if (r.empty_cluster_moves > 0) {
      EXPECT_LT(moved.objective.back(), r.objective.back()) << "seed " << seed;
    }
  }
  EXPECT_GE(checked_with_empty, 3) << "too few seeds produced empty words to test the rule";
}

TEST(KMeans, FewerSamplesThanWordsFailsClearly) {
  const Eigen::MatrixXf X = uniformData(4, 50, 7);
  KMeansParams p;
  p.num_words = 100;
  try {
    KMeans(p).fit(X);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("50 samples for 100 words"), std::string::npos)
        << e.what();
  }
  Eigen::MatrixXf bad = uniformData(4, 200, 7);
  bad(2, 3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(KMeans(p).fit(bad), std::invalid_argument);
}

TEST(KMeans, SamplingPerFrameIsSeededAndOrderIndependent) {
  std::vector<kdes::LocalDescriptors> frames(4);
  for (int f = 0; f < 4; ++f) {
    frames[f].values = uniformData(3, f == 2 ? 6 : 40, 20 + f);
    frames[f].positions = Eigen::Matrix2Xf::Zero(2, frames[f].values.cols());
  }
  const Eigen::MatrixXf s = kdes::pooling::sampleDescriptors(frames, 10, 99);
  EXPECT_EQ(s.cols(), 10 + 10 + 6 + 10);  // a frame with fewer descriptors gives all of them
  EXPECT_EQ(s, kdes::pooling::sampleDescriptors(frames, 10, 99));
  EXPECT_NE(s, kdes::pooling::sampleDescriptors(frames, 10, 98));
  // Frame 3's sample depends only on (seed, frame index), not on the other frames.
  const Eigen::MatrixXf alone = kdes::pooling::sampleFrameDescriptors(frames[3], 10, 99, 3);
  EXPECT_EQ(alone, s.rightCols(10));
  // Every sampled column is a column of its frame.
  for (int j = 0; j < 10; ++j) {
    bool hit = false;
    for (int i = 0; i < 40; ++i) hit |= frames[0].values.col(i) == s.col(j);
    EXPECT_TRUE(hit);
  }
}
