// Tests of the covariance descriptor (Fehr et al., ICRA 2014): feature-set codes, the
// covariance / ridge / log / vectorisation maths against slow obvious references,
// invariances, principal curvatures on spheres, the pcl::Feature adapter, real frames.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/core.hpp>
#include <random>
#include <set>

#include "covariance_test_frames.h"
#include "kdes/features/covariance_descriptor.h"
#include "kdes/features/covariance_estimation.h"
#include "kdes/frames/dataset.h"
#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

namespace {

using kdes::CovarianceFeatureSet;

Eigen::MatrixXd randomSpd(int d, std::mt19937& rng, double cond = 1e3) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd a(d, d);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) a(i, j) = g(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::MatrixXd q = qr.householderQ();
  Eigen::VectorXd lambda(d);
  for (int i = 0; i < d; ++i) lambda[i] = std::pow(cond, static_cast<double>(i) / (d - 1)) * 1e-2;
  return q * lambda.asDiagonal() * q.transpose();
}

// N x d correlated features: random mixing of Gaussian sources, plus offsets of very
// different scales (as real features have).
Eigen::MatrixXf correlatedFeatures(int n, int d, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  Eigen::MatrixXf s(n, d), mix(d, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) s(i, j) = g(rng);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) mix(i, j) = (i == j ? 1.0f : 0.3f * g(rng));
  Eigen::MatrixXf f = s * mix;
  for (int j = 0; j < d; ++j) f.col(j).array() += 10.0f * static_cast<float>(j % 5);
  return f;
}

// Slow obvious reference: explicit double sums over pairs, (1/(N-1)).
Eigen::MatrixXd naiveCovariance(const Eigen::MatrixXf& f) {
  const int n = static_cast<int>(f.rows()), d = static_cast<int>(f.cols());
  Eigen::MatrixXd c(d, d);
  for (int a = 0; a < d; ++a)
    for (int b = 0; b < d; ++b) {
      double ma = 0, mb = 0;
      for (int i = 0; i < n; ++i) {
        ma += f(i, a);
        mb += f(i, b);
      }
      ma /= n;
      mb /= n;
      double s = 0;
      for (int i = 0; i < n; ++i) s += (f(i, a) - ma) * (f(i, b) - mb);
      c(a, b) = s / (n - 1);
    }
  return c;
}

// exp of a symmetric matrix, by eigen-decomposition (reference for logSpd).
Eigen::MatrixXd expSym(const Eigen::MatrixXd& s) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(s);
  return es.eigenvectors() * es.eigenvalues().array().exp().matrix().asDiagonal() *
         es.eigenvectors().transpose();
}

// "x=120 y=120 ..." : how many sampled points have each feature finite (failure messages).
std::string finiteCounts(const kdes::frames::RGBDFrame& frame, const std::string& codes) {
  pcl::PointCloud<kdes::CovariancePointFeatures> pts;
  kdes::computeCovariancePointFeatures(frame, CovarianceFeatureSet::parse(codes), pts);
  std::string counts;
  for (int j = 0; j < 22; ++j) {
    int c = 0;
    for (const auto& p : pts.points) c += std::isfinite(p.values[j]);
    counts += std::string(kdes::covarianceFeatureName(j)) + "=" + std::to_string(c) + " ";
  }
  return counts;
}

}  // namespace

// ---------------------------------------------------------------- feature-set codes
TEST(CovarianceFeatureSet, ParsesThePapersCodes) {
  EXPECT_EQ(CovarianceFeatureSet::parse("PCN").dimension(), 9);
  EXPECT_EQ(CovarianceFeatureSet::parse("PCNK").dimension(), 10);
  EXPECT_EQ(CovarianceFeatureSet::parse("PCIM").dimension(), 13);
  EXPECT_EQ(CovarianceFeatureSet::parse("PCIMIDN").dimension(), 19);
  EXPECT_EQ(CovarianceFeatureSet::parse("PCIMIDNK").dimension(), 20);
  EXPECT_EQ(CovarianceFeatureSet::parse("PCIMIDNKk").dimension(), 22);
  EXPECT_EQ(CovarianceFeatureSet::parse("PCIMIDNKk"), CovarianceFeatureSet::all());
  EXPECT_EQ(CovarianceFeatureSet::parse("PCIMIDNKk").codes(), "PCIMDNKk");
  EXPECT_EQ(CovarianceFeatureSet::parse("NCP").codes(), "PCN");  // order of letters does not matter
  const auto pcn = CovarianceFeatureSet::parse("PCN");
  const std::vector<int> expect = {0, 1, 2, 3, 4, 5, 16, 17, 18};
  EXPECT_EQ(pcn.indices(), expect);
  EXPECT_TRUE(pcn.needsColor());
  EXPECT_TRUE(pcn.needsNormals());
  EXPECT_FALSE(pcn.needsCurvatures());
  const auto m = CovarianceFeatureSet::parse("M");
  ASSERT_EQ(m.dimension(), 1);
  EXPECT_EQ(m.indices()[0], static_cast<int>(kdes::CovarianceFeature::GradientMagnitude));
  const auto k = CovarianceFeatureSet::parse("k");
  EXPECT_EQ(k.indices(), (std::vector<int>{20, 21}));
  EXPECT_STREQ(kdes::covarianceFeatureName(12), "M");
  EXPECT_STREQ(kdes::covarianceFeatureName(21), "c2");
}

TEST(CovarianceFeatureSet, UnknownLetterIsAnErrorNamingIt) {
  try {
    CovarianceFeatureSet::parse("PCXN");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'X'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("PCXN"), std::string::npos) << msg;
    EXPECT_NE(msg.find("position 2"), std::string::npos) << msg;
  }
  EXPECT_THROW(CovarianceFeatureSet::parse(""), std::invalid_argument);
  EXPECT_THROW(CovarianceFeatureSet::parse("pcn"), std::invalid_argument);  // case matters: k != K
  EXPECT_THROW(
      kdes::computeCovarianceDescriptor(kdes::test::flatFrame(41, 21, 800, {1, 2, 3}), "PQ"),
      std::invalid_argument);
}

TEST(CovarianceFeatureSet, FifteenEvaluatedSetsHaveRegisteredSignatures) {
  const auto sets = kdes::paperFeatureSets();
  ASSERT_EQ(sets.size(), 15u);
  const std::vector<int> registered = {6, 21, 28, 45, 55, 78, 91, 136, 190, 210, 253};
  std::vector<std::uint32_t> masks;
  for (const auto& s : sets) {
    const auto fs = CovarianceFeatureSet::parse(s);
    masks.push_back(fs.mask());
    EXPECT_NE(
        std::find(registered.begin(), registered.end(), kdes::covarianceVectorSize(fs.dimension())),
        registered.end())
        << s;
  }
  std::sort(masks.begin(), masks.end());
  EXPECT_EQ(std::unique(masks.begin(), masks.end()), masks.end()) << "duplicate feature sets";
}

// ---------------------------------------------------------------- maths
TEST(CovarianceMatrix, MatchesNaiveReferenceAndIsSymmetric) {
  const Eigen::MatrixXf f = correlatedFeatures(300, 22, 7);
  const Eigen::MatrixXd c = kdes::covarianceMatrix(f);
  const Eigen::MatrixXd ref = naiveCovariance(f);
  EXPECT_LT((c - ref).norm(), 1e-10 * ref.norm());
  EXPECT_EQ((c - c.transpose()).norm(), 0.0);
  EXPECT_THROW(kdes::covarianceMatrix(Eigen::MatrixXf::Zero(1, 3)), std::invalid_argument);
}

TEST(CovarianceMatrix, AddingAConstantToAFeatureLeavesCovarianceAndDescriptorUnchanged) {
  Eigen::MatrixXf f = correlatedFeatures(400, 13, 11);
  const auto r0 = kdes::logCovarianceDescriptor(f);
  ASSERT_TRUE(r0.ok());
  f.col(4).array() += 3.5f;   // a small offset
  f.col(9).array() -= 250.f;  // and a large one (float rounding of the inputs changes slightly)
  const auto r1 = kdes::logCovarianceDescriptor(f);
  ASSERT_TRUE(r1.ok());
  EXPECT_LT((r1.covariance - r0.covariance).norm(), 1e-4 * r0.covariance.norm());
  EXPECT_LT((r1.descriptor - r0.descriptor).norm(), 1e-3 * r0.descriptor.norm());
  // Exactly in double: the two-pass covariance removes the mean before the products.
  Eigen::MatrixXd fd = f.cast<double>();
  const Eigen::MatrixXd c0 = kdes::covarianceMatrixD(fd);
  fd.col(2).array() += 1.25;  // exactly representable shift
  EXPECT_LT((kdes::covarianceMatrixD(fd) - c0).norm(), 1e-12 * c0.norm());
}

TEST(CovarianceMatrix, VectorisationGivesTheLogEuclideanDistance) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const int d = trial == 0 ? 22 : 3 + 4 * trial;
    const Eigen::MatrixXd a = randomSpd(d, rng), b = randomSpd(d, rng);
    const Eigen::MatrixXd la = kdes::logSpd(a), lb = kdes::logSpd(b);
    // logSpd is the inverse of the matrix exponential.
    EXPECT_LT((expSym(la) - a).norm(), 1e-9 * a.norm());
    const Eigen::VectorXd va = kdes::vectorizeSymmetric(la), vb = kdes::vectorizeSymmetric(lb);
    ASSERT_EQ(va.size(), d * (d + 1) / 2);
    const double frob = (la - lb).norm();
    EXPECT_NEAR((va - vb).norm(), frob, 1e-9 * std::max(1.0, frob));
    EXPECT_NEAR(kdes::logEuclideanDistance(a, b), frob, 1e-9 * std::max(1.0, frob));
    EXPECT_LT((kdes::unvectorizeSymmetric(va) - la).norm(), 1e-12 * la.norm());
  }
  EXPECT_EQ(kdes::covarianceVectorSize(22), 253);
  EXPECT_THROW(kdes::unvectorizeSymmetric(Eigen::VectorXd::Zero(5)), std::invalid_argument);
  EXPECT_THROW(kdes::logSpd(-Eigen::MatrixXd::Identity(3, 3)), std::invalid_argument);
  EXPECT_THROW(
      kdes::logEuclideanDistance(Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(4, 4)),
      std::invalid_argument);
}

TEST(CovarianceMatrix, RidgeIsTiedToTheTraceAndMakesSingularMatricesSpd) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(4, 4);
  c(0, 0) = 8.0;
  c(1, 1) = 4.0;  // two zero-variance features
  const Eigen::MatrixXd r = kdes::regularizeCovariance(c);
  const double eps = 1e-6 * 12.0 / 4.0;
  EXPECT_NEAR(r(2, 2), eps, 1e-18);
  EXPECT_NEAR(r(0, 0), 8.0 + eps, 1e-15);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(r);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  EXPECT_TRUE(kdes::logSpd(r).allFinite());
  EXPECT_GT(kdes::regularizeCovariance(Eigen::MatrixXd::Zero(3, 3))(0, 0), 0.0);  // absolute floor
}

// Rotating the object rotates the P (x, y, z) and N (nx, ny, nz) features; with
// T = blockdiag(R on P, 1..., R on N, 1...) orthogonal, C' = T C T^T and
// log C' = T (log C) T^T (the ridge eps I commutes with T). So: every entry (i, j) of
// log C with neither i nor j in P or N is unchanged; the entries in those rows/columns
// move exactly as T L T^T; distances between two objects rotated alike are unchanged.
TEST(CovarianceMatrix, RotationChangesOnlyTheRotatedFeaturesRowsAndColumns) {
  const int d = 22;
  Eigen::MatrixXf f = correlatedFeatures(600, d, 5), g = correlatedFeatures(600, d, 6);
  const Eigen::Matrix3f rot = (Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()) *
                               Eigen::AngleAxisf(-1.1f, Eigen::Vector3f::UnitZ()))
                                  .toRotationMatrix();
  Eigen::MatrixXd t = Eigen::MatrixXd::Identity(d, d);
  t.block<3, 3>(0, 0) = rot.cast<double>();
  t.block<3, 3>(16, 16) = rot.cast<double>();
  auto rotate = [&](const Eigen::MatrixXf& x) {
    Eigen::MatrixXf y = x;
    y.block(0, 0, x.rows(), 3) = x.block(0, 0, x.rows(), 3) * rot.transpose();
    y.block(0, 16, x.rows(), 3) = x.block(0, 16, x.rows(), 3) * rot.transpose();
    return y;
  };
  const auto a = kdes::logCovarianceDescriptor(f), ar = kdes::logCovarianceDescriptor(rotate(f));
  const auto b = kdes::logCovarianceDescriptor(g), br = kdes::logCovarianceDescriptor(rotate(g));
  ASSERT_TRUE(a.ok() && ar.ok() && b.ok() && br.ok());
  const Eigen::MatrixXd la = kdes::unvectorizeSymmetric(a.descriptor.cast<double>());
  const Eigen::MatrixXd lar = kdes::unvectorizeSymmetric(ar.descriptor.cast<double>());
  auto rotated = [](int i) { return i < 3 || (i >= 16 && i < 19); };
  double max_unrotated = 0, max_rotated_change = 0;
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) {
      const double diff = std::abs(lar(i, j) - la(i, j));
      if (!rotated(i) && !rotated(j))
        max_unrotated = std::max(max_unrotated, diff);
      else
        max_rotated_change = std::max(max_rotated_change, diff);
    }
  EXPECT_LT(max_unrotated, 1e-4);
  EXPECT_GT(max_rotated_change, 1e-2);  // the P and N rows did change
  EXPECT_LT((lar - t * la * t.transpose()).norm(), 1e-4 * la.norm());
  EXPECT_NEAR((ar.descriptor - br.descriptor).norm(), (a.descriptor - b.descriptor).norm(),
              1e-4 * (a.descriptor - b.descriptor).norm());
}

TEST(CovarianceMatrix, TooFewValidPointsGiveNaNAndAReason) {
  Eigen::MatrixXf f = correlatedFeatures(40, 9, 1);
  for (int i = 0; i < 10; ++i)
    f(i, i % 9) = std::numeric_limits<float>::quiet_NaN();  // 30 finite rows
  const auto r = kdes::logCovarianceDescriptor(f);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.num_points, 30);
  EXPECT_NE(r.failure_reason.find("need at least 32"), std::string::npos) << r.failure_reason;
  ASSERT_EQ(r.descriptor.size(), 45);
  EXPECT_TRUE(r.descriptor.array().isNaN().all());
  // d + 1 bound for large d.
  const auto r2 = kdes::logCovarianceDescriptor(correlatedFeatures(40, 45, 2));
  EXPECT_FALSE(r2.ok());
  EXPECT_NE(r2.failure_reason.find("need at least 46"), std::string::npos) << r2.failure_reason;
  EXPECT_TRUE(kdes::logCovarianceDescriptor(correlatedFeatures(46, 45, 2)).ok());
}

// ---------------------------------------------------------------- per-point features
TEST(CovarianceFeatures, FlatUniformObjectGivesSpdCovarianceAndFiniteDescriptor) {
  const auto frame = kdes::test::flatFrame(61, 41, 800, cv::Vec3b(30, 120, 200));
  const auto set = CovarianceFeatureSet::all();
  const auto r = kdes::computeCovarianceDescriptorDetailed(frame, set);
  ASSERT_TRUE(r.ok()) << r.failure_reason;
  EXPECT_EQ(r.object_pixels, 41 * 41);
  EXPECT_TRUE(r.descriptor.allFinite());
  ASSERT_EQ(r.descriptor.size(), 253);
  // z, colour, intensity and its derivatives, depth slopes, normal, curvatures: constant.
  for (int i : {2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21})
    EXPECT_LT(r.covariance(i, i), 1e-9) << kdes::covarianceFeatureName(i);
  EXPECT_GT(r.covariance(0, 0), 1.0);  // x in cm over a 41-pixel (~5.7 cm) square
  const Eigen::MatrixXd reg = kdes::regularizeCovariance(r.covariance);
  EXPECT_LT((reg - reg.transpose()).norm(), 1e-15);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(reg);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  // The normal of a fronto-parallel plane faces the camera.
  pcl::PointCloud<kdes::CovariancePointFeatures> cloud;
  kdes::computeCovariancePointFeatures(frame, set, cloud);
  for (const auto& p : cloud.points) {
    ASSERT_NEAR(p.values[18], -1.0f, 1e-5f);
    ASSERT_NEAR(p.values[20], 0.0f, 1e-3f);
  }
}

TEST(CovarianceFeatures, NormalsFaceTheSensorAndThreadCountDoesNotMatter) {
  const auto frame = kdes::test::sphereFrame(121, 0.05, {0.01, -0.005, 0.6});
  kdes::CovarianceDescriptorOptions o1, o2;
  o1.features.num_threads = 1;
  o2.features.num_threads = 2;
  const auto set = CovarianceFeatureSet::all();
  pcl::PointCloud<kdes::CovariancePointFeatures> c1, c2;
  kdes::computeCovariancePointFeatures(frame, set, c1, o1.features);
  kdes::computeCovariancePointFeatures(frame, set, c2, o2.features);
  ASSERT_EQ(c1.size(), c2.size());
  int finite_normals = 0;
  for (std::size_t i = 0; i < c1.size(); ++i) {
    ASSERT_EQ(0,
              std::memcmp(c1.points[i].values, c2.points[i].values, sizeof(c1.points[i].values)));
    const auto& p = c1.points[i];
    if (!std::isfinite(p.values[16])) continue;
    ++finite_normals;
    EXPECT_LT(p.values[16] * p.x + p.values[17] * p.y + p.values[18] * p.z, 0.0f);
  }
  EXPECT_GT(finite_normals, static_cast<int>(c1.size()) * 9 / 10);
  const auto r1 = kdes::computeCovarianceDescriptorDetailed(frame, set, o1);
  const auto r2 = kdes::computeCovarianceDescriptorDetailed(frame, set, o2);
  ASSERT_TRUE(r1.ok()) << r1.failure_reason;
  EXPECT_EQ(0, std::memcmp(r1.descriptor.data(), r2.descriptor.data(), sizeof(float) * 253));
}

// A sphere of radius R has c1 = c2 = 1/R and K = sqrt(2)/R (features in 1/cm).
TEST(CovarianceFeatures, PrincipalCurvaturesOfSpheresOfKnownRadius) {
  for (double R : {0.03, 0.06, 0.12}) {
    const double dist = 0.5 + R;
    const int size = 2 * static_cast<int>(std::ceil(R * 570.3 / (dist - R))) + 21;
    const auto frame = kdes::test::sphereFrame(size, R, {0, 0, dist}, false);
    kdes::CovariancePointFeatureOptions opt;
    opt.max_points = 0;
    pcl::PointCloud<kdes::CovariancePointFeatures> cloud;
    kdes::computeCovariancePointFeatures(frame, CovarianceFeatureSet::parse("PNKk"), cloud, opt);
    std::vector<float> c1, c2, k;
    const Eigen::Vector3f centre(0, 0, static_cast<float>(dist));
    for (const auto& p : cloud.points) {
      // Interior: at least one neighbourhood radius inside the silhouette (view angle < 50 deg).
      const Eigen::Vector3f q(p.x, p.y, p.z), n = (q - centre).normalized();
      if (-n.dot(q.normalized()) < 0.65f || !std::isfinite(p.values[20])) continue;
      c1.push_back(p.values[20]);
      c2.push_back(p.values[21]);
      k.push_back(p.values[19]);
    }
    ASSERT_GT(c1.size(), 50u) << "R = " << R;
    auto median = [](std::vector<float> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    const double inv_r_cm = 1.0 / (100.0 * R);
    std::printf(
        "[sphere R = %.2f m] median c1 %.4f, c2 %.4f, K %.4f /cm; expected c %.4f, K %.4f (%zu "
        "points)\n",
        R, median(c1), median(c2), median(k), inv_r_cm, std::sqrt(2.0) * inv_r_cm, c1.size());
    EXPECT_NEAR(median(c1), inv_r_cm, 0.15 * inv_r_cm) << "R = " << R;
    EXPECT_NEAR(median(c2), inv_r_cm, 0.15 * inv_r_cm) << "R = " << R;
    EXPECT_NEAR(median(k), std::sqrt(2.0) * inv_r_cm, 0.15 * std::sqrt(2.0) * inv_r_cm)
        << "R = " << R;
  }
}

// A 180-degree image rotation about the principal point maps the cloud by
// (x, y, z) -> (-x, -y, z): the features x, y, Ix, Iy, Dx, Dy, nx, ny change sign, all
// others (colour, I, second derivatives, magnitudes, z, nz, curvatures) are unchanged. With
// T = diag(+-1), log C' = T (log C) T: entries with exactly one flipped index change
// sign, the rest are equal.
TEST(CovarianceFeatures, ImageRotationBy180DegreesFlipsOnlyTheOddFeaturesBlocks) {
  const auto frame = kdes::test::sphereFrame(131, 0.05, {0.012, -0.008, 0.62});
  kdes::frames::RGBDFrame rot = frame;  // fresh images below (a copy shares the pixels)
  rot.color = cv::Mat();
  rot.depth = cv::Mat();
  rot.mask = cv::Mat();
  cv::rotate(frame.color, rot.color, cv::ROTATE_180);
  cv::rotate(frame.depth, rot.depth, cv::ROTATE_180);
  cv::rotate(frame.mask, rot.mask, cv::ROTATE_180);
  kdes::CovarianceDescriptorOptions opt;
  opt.features.max_points = 0;  // every pixel, so the sampling is symmetric too
  const auto set = CovarianceFeatureSet::all();
  const auto a = kdes::computeCovarianceDescriptorDetailed(frame, set, opt);
  const auto b = kdes::computeCovarianceDescriptorDetailed(rot, set, opt);
  ASSERT_TRUE(a.ok() && b.ok()) << a.failure_reason << b.failure_reason;
  EXPECT_EQ(a.valid_points, b.valid_points);
  const std::vector<int> flipped = {0, 1, 7, 8, 13, 14, 16, 17};
  Eigen::VectorXd t = Eigen::VectorXd::Ones(22);
  for (int i : flipped) t[i] = -1;
  const Eigen::MatrixXd la = kdes::unvectorizeSymmetric(a.descriptor.cast<double>());
  const Eigen::MatrixXd lb = kdes::unvectorizeSymmetric(b.descriptor.cast<double>());
  const Eigen::MatrixXd expect = t.asDiagonal() * la * t.asDiagonal();
  Eigen::Index mi = 0, mj = 0;
  const double worst = (lb - expect).cwiseAbs().maxCoeff(&mi, &mj);
  EXPECT_LT(worst, 2e-3 * la.cwiseAbs().maxCoeff())
      << "worst entry (" << kdes::covarianceFeatureName(static_cast<int>(mi)) << ", "
      << kdes::covarianceFeatureName(static_cast<int>(mj)) << "): " << lb(mi, mj) << " vs "
      << expect(mi, mj) << "; raw covariance there " << b.covariance(mi, mj) << " vs "
      << a.covariance(mi, mj);
  // ... and the sign flips are real: the cross terms are not all zero.
  double cross = 0;
  for (int i = 0; i < 22; ++i)
    for (int j = 0; j < 22; ++j)
      if (t[i] * t[j] < 0) cross = std::max(cross, std::abs(la(i, j)));
  EXPECT_GT(cross, 0.05);
}

TEST(CovarianceFeatures, DataProblemsGiveNaNAndAReason) {
  auto frame = kdes::test::flatFrame(61, 41, 800, cv::Vec3b(30, 120, 200));
  std::string why;
  // Tiny object: 5 x 5 = 25 points < 32.
  auto tiny = frame;
  tiny.mask = cv::Mat(frame.mask.size(), CV_8UC1, cv::Scalar(0));  // new pixels, frame's stay
  tiny.mask(cv::Rect(10, 10, 5, 5)).setTo(255);
  Eigen::VectorXf v = kdes::computeCovarianceDescriptor(tiny, "PCN", {}, &why);
  EXPECT_EQ(v.size(), 45);
  EXPECT_TRUE(v.array().isNaN().all());
  EXPECT_NE(why.find("too few valid points"), std::string::npos) << why;
  // No colour but colour features asked for.
  auto depth_only = frame;
  depth_only.color = cv::Mat();
  v = kdes::computeCovarianceDescriptor(depth_only, "PCN", {}, &why);
  EXPECT_TRUE(v.array().isNaN().all());
  EXPECT_NE(why.find("needs colour"), std::string::npos) << why;
  v = kdes::computeCovarianceDescriptor(depth_only, "PDNKk", {}, &why);
  EXPECT_TRUE(why.empty()) << why << "; finite per feature: " << finiteCounts(depth_only, "PDNKk");
  EXPECT_TRUE(v.allFinite());
  // No depth at all.
  auto no_depth = frame;
  no_depth.depth = cv::Mat(frame.depth.size(), CV_16UC1, cv::Scalar(0));
  v = kdes::computeCovarianceDescriptor(no_depth, "PN", {}, &why);
  EXPECT_NE(why.find("no pixel with a depth reading"), std::string::npos) << why;
  // Malformed frame: an exception naming the problem.
  auto bad = frame;
  frame.depth.convertTo(bad.depth, CV_32F);
  try {
    kdes::computeCovarianceDescriptor(bad, "PN");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CV_16UC1"), std::string::npos);
  }
}

// ---------------------------------------------------------------- pcl::Feature adapter
TEST(CovarianceEstimation, OnePointPerObjectEqualToTheFrontEnd) {
  const auto frame = kdes::test::sphereFrame(121, 0.05, {0.01, -0.005, 0.6});
  pcl::PointCloud<kdes::CovariancePointFeatures>::Ptr feats(
      new pcl::PointCloud<kdes::CovariancePointFeatures>);
  kdes::computeCovariancePointFeatures(frame, CovarianceFeatureSet::all(), *feats);
  kdes::CovarianceEstimation<kdes::CovariancePointFeatures, kdes::CovarianceSignature253> est;
  EXPECT_EQ(est.getClassName(), "CovarianceEstimation");
  est.setInputCloud(feats);
  est.setNumberOfThreads(2);
  pcl::PointCloud<kdes::CovarianceSignature253> out;
  est.compute(out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out.is_dense);
  EXPECT_TRUE(est.getFailureReason().empty());
  const auto ref = kdes::computeCovarianceDescriptorDetailed(frame, CovarianceFeatureSet::all());
  ASSERT_TRUE(ref.ok());
  EXPECT_EQ(est.getNumberOfValidPoints(), ref.valid_points);
  for (int i = 0; i < 253; ++i) ASSERT_EQ(out[0].values[i], ref.descriptor[i]) << i;
  EXPECT_LT((est.getCovarianceMatrix() - ref.covariance).norm(), 1e-12 * ref.covariance.norm());

  // A sub-set of the points through indices_, and a 9-feature set into a 45-float type.
  kdes::CovarianceEstimation<kdes::CovariancePointFeatures, kdes::CovarianceSignature45> est9;
  est9.setInputCloud(feats);
  est9.setFeatureSet("PCN");
  pcl::IndicesPtr idx(new pcl::Indices);
  for (int i = 0; i < static_cast<int>(feats->size()); i += 2) idx->push_back(i);
  est9.setIndices(idx);
  pcl::PointCloud<kdes::CovarianceSignature45> out9;
  est9.compute(out9);
  ASSERT_EQ(out9.size(), 1u);
  Eigen::MatrixXf f(idx->size(), 9);
  const auto cols = CovarianceFeatureSet::parse("PCN").indices();
  for (std::size_t i = 0; i < idx->size(); ++i)
    for (int j = 0; j < 9; ++j)
      f(static_cast<Eigen::Index>(i), j) = (*feats)[(*idx)[i]].values[cols[j]];
  const auto r9 = kdes::logCovarianceDescriptor(f);
  for (int i = 0; i < 45; ++i) ASSERT_EQ(out9[0].values[i], r9.descriptor[i]);
}

TEST(CovarianceEstimation, DimensionMismatchAndTooFewPoints) {
  pcl::PointCloud<kdes::CovariancePointFeatures>::Ptr feats(
      new pcl::PointCloud<kdes::CovariancePointFeatures>);
  const Eigen::MatrixXf f = correlatedFeatures(20, 22, 4);
  feats->resize(20);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 22; ++j) (*feats)[i].values[j] = f(i, j);
  kdes::CovarianceEstimation<kdes::CovariancePointFeatures, kdes::CovarianceSignature253> est;
  est.setInputCloud(feats);
  est.setFeatureSet("PCN");  // 45 values into a 253-float type
  pcl::PointCloud<kdes::CovarianceSignature253> out;
  est.compute(out);
  EXPECT_EQ(out.size(), 0u);
  EXPECT_NE(est.getFailureReason().find("45"), std::string::npos) << est.getFailureReason();
  EXPECT_NE(est.getFailureReason().find("253"), std::string::npos) << est.getFailureReason();
  est.setFeatureSet(CovarianceFeatureSet::all());
  est.compute(out);  // 20 points < 32
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out.is_dense);
  for (float v : out[0].values) ASSERT_TRUE(std::isnan(v));
  EXPECT_NE(est.getFailureReason().find("too few valid points"), std::string::npos);
  EXPECT_THROW(est.setFeatureSet("PCz"), std::invalid_argument);
}

TEST(CovarianceEstimation, SignaturesAreWritableToPcd) {
  pcl::PointCloud<kdes::CovarianceSignature253> c;
  c.resize(2);
  for (int i = 0; i < 253; ++i) {
    c[0].values[i] = 0.5f * i - 3.0f;
    c[1].values[i] = -1.0f / (i + 1);
  }
  kdes::test::TempDir dir("kdes_cov");
  const std::string path = dir.str() + "/sig.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, c), 0);
  pcl::PointCloud<kdes::CovarianceSignature253> back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  ASSERT_EQ(back.size(), 2u);
  for (int i = 0; i < 253; ++i) {
    EXPECT_EQ(back[0].values[i], c[0].values[i]);
    EXPECT_EQ(back[1].values[i], c[1].values[i]);
  }
  pcl::PointCloud<kdes::CovariancePointFeatures> pts;
  pts.resize(1);
  pts[0].x = 1;
  for (int i = 0; i < 22; ++i) pts[0].values[i] = static_cast<float>(i);
  ASSERT_EQ(pcl::io::savePCDFileASCII(dir.str() + "/pts.pcd", pts), 0);
  pcl::PointCloud<kdes::CovariancePointFeatures> pts_back;
  ASSERT_EQ(pcl::io::loadPCDFile(dir.str() + "/pts.pcd", pts_back), 0);
  EXPECT_EQ(pts_back[0].values[21], 21.0f);
}

// ---------------------------------------------------------------- real frames
TEST(CovarianceRealFrames, EverySampledFrameGivesAFiniteDescriptor) {
  const auto root = kdes::test::sharedData("rgbd-object-sample");
  KDES_REQUIRE_PATH(root);
  const auto ds = kdes::frames::Dataset::scan(root.string());
  // Every 10th frame of each video, plus every frame of the small instances (<= 3 frames).
  std::map<std::string, int> per_instance;
  for (const auto& e : ds.entries()) ++per_instance[e.id.instanceName()];
  kdes::frames::DatasetFilter every10;
  every10.subsample = 10;
  const auto sub = ds.filtered(every10);
  std::set<std::string> stems;
  std::vector<kdes::frames::DatasetEntry> entries;
  for (const auto& e : sub.entries()) entries.push_back(e);
  for (const auto& e : ds.entries())
    if (per_instance[e.id.instanceName()] <= 3) entries.push_back(e);
  for (const auto& e : entries) stems.insert(e.paths.depth);
  ASSERT_GT(stems.size(), 250u);
  int frames = 0;
  for (const std::string& depth_path : stems) {
    const auto it = std::find_if(entries.begin(), entries.end(),
                                 [&](const auto& e) { return e.paths.depth == depth_path; });
    const auto frame = kdes::frames::loadFrame(it->paths);
    for (const char* codes : {"PCN", "PCIMIDNKk"}) {
      const auto r =
          kdes::computeCovarianceDescriptorDetailed(frame, CovarianceFeatureSet::parse(codes));
      ASSERT_TRUE(r.ok()) << depth_path << " " << codes << ": " << r.failure_reason;
      ASSERT_TRUE(r.descriptor.allFinite()) << depth_path << " " << codes;
      EXPECT_GE(r.valid_points, 32);
    }
    ++frames;
  }
  EXPECT_EQ(frames, static_cast<int>(stems.size()));
}

TEST(CovarianceRealFrames, DepthOnlySampleGivesFiniteGeometricDescriptors) {
  const auto root = kdes::test::sharedData("rgbd-object-depthonly-sample");
  KDES_REQUIRE_PATH(root);
  const auto ds = kdes::frames::Dataset::scan(root.string());
  ASSERT_GT(ds.size(), 100u);
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto frame = ds.load(i);
    std::string why;
    const Eigen::VectorXf v = kdes::computeCovarianceDescriptor(frame, "PDNKk", {}, &why);
    ASSERT_TRUE(why.empty()) << ds.entries()[i].paths.depth << ": " << why << "; "
                             << finiteCounts(frame, "PDNKk");
    ASSERT_TRUE(v.allFinite()) << ds.entries()[i].paths.depth;
  }
}
