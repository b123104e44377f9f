// Unit tests of the cloud kernel descriptors: exactness of the fast kernels against slow
// obvious implementations, invariances, PCL semantics, degenerate input, determinism.
#include <gtest/gtest.h>
#include <pcl/common/transforms.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/io/pcd_io.h>
#include <pcl/search/kdtree.h>
#include <pcl/search/organized.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "kdes/core/basis.h"
#include "kdes/core/kernels.h"
#include "kdes/core/local_kpca.h"
#include "kdes/core/size_kernel_table.h"
#include "kdes/core/spin_kernel.h"
#include "kdes/features/cloud_grid.h"
#include "kdes/features/depth_normals.h"
#include "kdes/features/kpca_shape.h"
#include "kdes/features/size_kdes.h"
#include "kdes/features/spin_kdes.h"
#include "kdes/features/to_local_descriptors.h"
#include "test_utils.h"

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// An organized W x H cloud of a bumpy surface seen by a pinhole camera (f = 570.3) at
// about 0.8 m, with a background step and a few holes: stands in for a crop.
Cloud::Ptr syntheticCloud(int W = 64, int H = 56, bool holes = true) {
  Cloud::Ptr c(new Cloud(W, H));
  for (int r = 0; r < H; ++r)
    for (int col = 0; col < W; ++col) {
      auto& p = (*c)(col, r);
      if (holes && ((r * 7 + col * 3) % 23 == 0 || (col > 50 && r < 6))) {
        p.x = p.y = p.z = kNaN;
        continue;
      }
      const double u = col - W / 2.0, v = r - H / 2.0;
      double z = 0.8 + 0.02 * std::sin(0.15 * col) * std::cos(0.11 * r) + 0.0004 * u;
      if (col < 6) z += 0.15;  // a step to the background
      p.x = static_cast<float>(u * z / 570.3);
      p.y = static_cast<float>(v * z / 570.3);
      p.z = static_cast<float>(z);
    }
  c->is_dense = false;
  return c;
}

Normals::Ptr depthNormals(const Cloud::ConstPtr& cloud) {
  kdes::DepthNormalEstimation<pcl::PointXYZ> ne;
  ne.setInputCloud(cloud);
  Normals::Ptr n(new Normals);
  ne.compute(*n);
  return n;
}

template <typename Sig>
bool isNaNRow(const Sig& s) {
  for (float v : s.histogram)
    if (!std::isnan(v)) return false;
  return true;
}

template <typename Sig>
double maxAbsDiff(const pcl::PointCloud<Sig>& a, const pcl::PointCloud<Sig>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    for (int k = 0; k < Sig::descriptorSize(); ++k) {
      const float x = a[i].histogram[k], y = b[i].histogram[k];
      if (std::isnan(x) != std::isnan(y)) return 1e30;
      if (!std::isnan(x)) m = std::max(m, double(std::fabs(x - y)));
    }
  return m;
}

template <typename Sig>
double maxAbs(const pcl::PointCloud<Sig>& a) {
  double m = 0;
  for (const auto& s : a)
    for (float v : s.histogram)
      if (!std::isnan(v)) m = std::max(m, double(std::fabs(v)));
  return m;
}

Eigen::Affine3f someRigidMotion() {
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.translate(Eigen::Vector3f(0.3f, -0.2f, 0.5f));
  T.rotate(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0.3f, 0.9f, -0.2f).normalized()));
  return T;
}

Normals::Ptr rotateNormals(const Normals& n, const Eigen::Affine3f& T) {
  Normals::Ptr out(new Normals(n));
  for (auto& p : *out)
    if (std::isfinite(p.normal_x)) p.getNormalVector3fMap() = T.linear() * p.getNormalVector3fMap();
  return out;
}

// ---------------------------------------------------------------- slow references

// The size descriptor by its definition: F = E (1/n) sum_p exp(-gamma (d_p - u)^2).
Eigen::VectorXd slowSize(const std::vector<double>& d, const Eigen::MatrixXd& E, const Eigen::VectorXd& u, double g) {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(u.size());
  for (double x : d)
    for (int j = 0; j < u.size(); ++j) r[j] += std::exp(-g * (x - u[j]) * (x - u[j]));
  return E * (r / static_cast<double>(d.size()));
}

// The spin map by its definition: for each point, the joint kernel against each of the
// 2500 joint basis points (angle fastest), summed and averaged.
Eigen::VectorXd slowSpinMap(const std::vector<std::array<double, 4>>& attrs) {
  Eigen::VectorXd map = Eigen::VectorXd::Zero(2500);
  double ka[50], ks[50];
  for (const auto& a : attrs) {
    const double sb = a[0], cb = a[1], eta = a[2], zeta = a[3];
    for (int t = 0; t < 50; ++t) {
      const double th = 2 * M_PI * t / 49.0;
      ka[t] = std::exp(-3 * (std::pow(sb - std::sin(th), 2) + std::pow(cb - std::cos(th), 2)));
    }
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 10; ++x) {
        const double ex = -0.05 + 0.1 * x / 9.0, ey = 0.05 * y / 4.0;
        ks[x + 10 * y] = std::exp(-300 * (std::pow(eta - ex, 2) + std::pow(zeta - ey, 2)));
      }
    for (int j = 0; j < 50; ++j)
      for (int t = 0; t < 50; ++t) map[t + 50 * j] += ka[t] * ks[j];
  }
  return map / static_cast<double>(attrs.size());
}

}  // namespace

// ---------------------------------------------------------------- grid

TEST(CloudGrid, FollowsThePackageFormula) {
  // W = 78: (78 - 20) mod 8 = 2 -> first reference column 1 + 19 = 20; last <= 77.
  const auto g = kdes::denseCloudGrid(78, 84);
  ASSERT_FALSE(g.empty());
  EXPECT_EQ(g[0] % 78, 20);
  // H = 84: (84 - 20) mod 8 = 0 -> rows 19, 27, ..., 83 (the last row: the edge quirk).
  EXPECT_EQ(g[0] / 78, 19);
  std::vector<int> rows;
  for (int idx : g)
    if (idx % 78 == 20) rows.push_back(idx / 78);
  EXPECT_EQ(rows.back(), 83);
  EXPECT_EQ(rows.size(), 9u);
  EXPECT_TRUE(kdes::denseCloudGrid(19, 100).empty());
  EXPECT_EQ(kdes::denseCloudGrid(20, 20).size(), 1u);
}

// ---------------------------------------------------------------- size

TEST(SizeKernelTable, CubicBinningMatchesExactKernel) {
  const Eigen::VectorXd u = kdes::core::linspace(0, 1, 100);
  const Eigen::MatrixXd U = u.transpose();
  const auto P = kdes::core::learnKernelPCA(kdes::core::gaussianKernel(U, U, 30), 50);
  kdes::core::SizeKernelTable table(u, 30, P.E);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> dist(0.f, 2.5f);  // beyond the table end too
  kdes::core::SizeKernelTable::Workspace ws;
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial * 37;
    std::vector<float> d(n);
    std::vector<double> dd(n);
    for (int i = 0; i < n; ++i) dd[i] = d[i] = (trial % 2 ? dist(rng) : 0.3f * dist(rng));
    std::vector<float> out(50);
    table.accumulate(d.data(), n, out.data(), ws);
    const Eigen::VectorXd ref = slowSize(dd, P.E, u, 30);
    for (int k = 0; k < 50; ++k) worst = std::max(worst, std::fabs(out[k] - ref[k]));
  }
  std::cout << "[ size table ] max |table - exact| = " << worst << " (h = 2.5 mm)\n";
  EXPECT_LT(worst, 2e-6);
}

TEST(SizeKDES, MatchesSlowDefinitionWithAllPoints) {
  auto cloud = syntheticCloud();
  kdes::SizeKDES<pcl::PointXYZ> f;
  f.setInputCloud(cloud);
  f.setMaxPoints(0);
  pcl::PointCloud<kdes::SizeKDESSignature50> out;
  f.compute(out);
  ASSERT_GT(out.size(), 10u);
  const auto E = f.projection();
  const Eigen::VectorXd u = f.basis();
  const auto& kp = f.getKeypointIndices();
  double worst = 0, scale = maxAbs(out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& p0 = (*cloud)[kp[i]];
    std::vector<double> d;
    for (const auto& q : *cloud)
      if (std::isfinite(q.z)) d.push_back((q.getVector3fMap() - p0.getVector3fMap()).cast<double>().norm());
    const Eigen::VectorXd ref = slowSize(d, E->E, u, 30);
    for (int k = 0; k < 50; ++k) worst = std::max(worst, std::fabs(out[i].histogram[k] - ref[k]));
  }
  std::cout << "[ size ] max |F - slow| / max|F| = " << worst / scale << "\n";
  EXPECT_LT(worst, 1e-5 * scale);
}

TEST(SizeKDES, PackageDefinitionSamplesAtMost1600PointsAndIsSeeded) {
  auto cloud = syntheticCloud(90, 80, false);  // 7200 points
  kdes::SizeKDES<pcl::PointXYZ> a, b, c;
  pcl::PointCloud<kdes::SizeKDESSignature50> oa, ob, oc, oall;
  for (auto* f : {&a, &b, &c}) f->setInputCloud(cloud);
  c.setSeed(7);
  a.compute(oa);
  b.compute(ob);
  c.compute(oc);
  EXPECT_EQ(maxAbsDiff(oa, ob), 0.0);
  EXPECT_GT(maxAbsDiff(oa, oc), 0.0);  // another seed, another sample
  a.setMaxPoints(0);
  a.compute(oall);
  // Sampling 1600 of 7200 points approximates the all-points mean (the golden random vs
  // det differences are 0.2 - 2.5 %).
  EXPECT_LT(maxAbsDiff(oa, oall), 0.05 * maxAbs(oall));
}

TEST(SizeKDES, InvariantToRigidMotion) {
  auto cloud = syntheticCloud();
  Cloud::Ptr moved(new Cloud);
  pcl::transformPointCloud(*cloud, *moved, someRigidMotion());
  for (auto def : {kdes::SizeDefinition::Package, kdes::SizeDefinition::Paper}) {
    kdes::SizeKDES<pcl::PointXYZ> f;
    f.setDefinition(def);
    pcl::PointCloud<kdes::SizeKDESSignature50> o1, o2;
    f.setInputCloud(cloud);
    f.compute(o1);
    f.setInputCloud(moved);
    f.compute(o2);
    ASSERT_GT(o1.size(), 0u);
    EXPECT_LT(maxAbsDiff(o1, o2), 1e-4 * maxAbs(o1)) << (def == kdes::SizeDefinition::Paper ? "paper" : "package");
  }
}

// ---------------------------------------------------------------- spin

TEST(SpinKernelMap, MatchesSlowDefinition) {
  kdes::core::SpinKernelParams p;
  const auto P = *kdes::SpinKDES<pcl::PointXYZ, pcl::Normal>().projection();
  kdes::core::SpinKernelMap map(p, P);
  kdes::core::SpinKernelMap dense(p, kdes::core::projectionFromMatrix(P.E));  // no structure given: E W, pruned
  EXPECT_TRUE(map.factored());
  EXPECT_TRUE(dense.factored());
  std::cout << "[ spin map ] support " << map.supportSize() << " (learned), " << dense.supportSize() << " (from E)\n";
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  kdes::core::SpinAttributes attrs;
  std::vector<std::array<double, 4>> slow;
  for (int i = 0; i < 300; ++i) {
    const double beta = M_PI * U(rng), eta = -0.05 + 0.1 * U(rng), zeta = 0.05 * U(rng);
    const float sb = static_cast<float>(std::sin(beta)), cb = static_cast<float>(std::cos(beta));
    attrs.push(sb, cb, static_cast<float>(eta), static_cast<float>(zeta));
    slow.push_back({double(sb), double(cb), double(float(eta)), double(float(zeta))});
  }
  const Eigen::VectorXd ref = P.E * slowSpinMap(slow);
  std::vector<float> out(200), out2(200), out3(200);
  kdes::core::SpinKernelMap::Workspace ws;
  map.describe(attrs, out.data(), ws);
  dense.describe(attrs, out2.data(), ws);
  map.describeDense(attrs, out3.data(), ws);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    worst = std::max(worst, std::fabs(out[k] - ref[k]));
    worst = std::max(worst, std::fabs(out2[k] - ref[k]));
    worst = std::max(worst, std::fabs(out3[k] - ref[k]));
  }
  std::cout << "[ spin map ] max |F - slow| = " << worst << ", max |F| = " << ref.cwiseAbs().maxCoeff() << "\n";
  EXPECT_LT(worst, 1e-5 * ref.cwiseAbs().maxCoeff());
}

TEST(SpinKDES, PlanarPatchHasZeroHeightAndZeroNormalAngle) {
  // A tilted plane: every normal equals the keypoint's, every point lies in its tangent plane.
  Cloud::Ptr plane(new Cloud(60, 60));
  for (int r = 0; r < 60; ++r)
    for (int c = 0; c < 60; ++c) {
      const double u = c - 30, v = r - 30;
      // plane z = 0.8 + 0.3 X: solve along the ray (u, v, f) / f.
      const double z = 0.8 / (1.0 - 0.3 * u / 570.3);
      (*plane)(c, r).getVector3fMap() = Eigen::Vector3f(float(u * z / 570.3), float(v * z / 570.3), float(z));
    }
  auto normals = depthNormals(plane);
  const Eigen::Vector3d n0 = (*normals)(30, 30).getNormalVector3fMap().cast<double>();
  const Eigen::Vector3d p0 = (*plane)(30, 30).getVector3fMap().cast<double>();
  for (int r = 12; r < 48; r += 5)
    for (int c = 12; c < 48; c += 5) {
      const auto a = kdes::core::spinAttribute(p0, n0, (*plane)(c, r).getVector3fMap().cast<double>(),
                                               (*normals)(c, r).getNormalVector3fMap().cast<double>());
      EXPECT_NEAR(a.eta, 0.0, 1e-6);
      EXPECT_NEAR(a.sin_beta, 0.0, 2e-3);  // sin of the angle, float normals
      EXPECT_NEAR(a.cos_beta, 1.0, 1e-6);
      EXPECT_NEAR(a.zeta, ((*plane)(c, r).getVector3fMap().cast<double>() - p0).norm(), 1e-6);
    }
  // The normal is the plane's (-0.3, 0, 1) normalised, pointing away from the sensor.
  EXPECT_NEAR(std::fabs(n0.dot(Eigen::Vector3d(-0.3, 0, 1).normalized())), 1.0, 1e-5);
  EXPECT_GE(n0.dot(p0), 0.0);
}

TEST(SpinKDES, MatchesSlowDefinitionWithAllCandidates) {
  auto cloud = syntheticCloud();
  auto normals = depthNormals(cloud);
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> f;
  f.setInputCloud(cloud);
  f.setInputNormals(normals);
  f.setMaxPoints(0);
  pcl::PointCloud<kdes::SpinKDESSignature200> out;
  f.compute(out);
  ASSERT_GT(out.size(), 10u);
  const auto E = f.projection();
  const auto& kp = f.getKeypointIndices();
  const int W = static_cast<int>(cloud->width), H = static_cast<int>(cloud->height);
  double worst = 0;
  int checked = 0;
  for (std::size_t i = 0; i < out.size(); i += 3) {
    const int c0 = kp[i] % W, r0 = kp[i] / W;
    const Eigen::Vector3d p0 = (*cloud)[kp[i]].getVector3fMap().cast<double>();
    Eigen::Vector3d n0 = (*normals)[kp[i]].getNormalVector3fMap().cast<double>();
    if (!n0.allFinite()) n0.setZero();
    std::vector<std::array<double, 4>> attrs;
    for (int c = std::max(0, c0 - 19); c <= std::min(W - 1, c0 + 21); ++c)
      for (int r = std::max(0, r0 - 19); r <= std::min(H - 1, r0 + 21); ++r) {
        const auto& q = (*cloud)(c, r);
        if (!std::isfinite(q.z)) continue;
        const Eigen::Vector3d p = q.getVector3fMap().cast<double>();
        if ((p - p0).norm() >= 0.05) continue;
        Eigen::Vector3d n = (*normals)(c, r).getNormalVector3fMap().cast<double>();
        if (!n.allFinite()) n.setZero();
        const double eta = n0.dot(p - p0);
        const double zeta = std::sqrt(std::max(0.0, (p - p0).squaredNorm() - eta * eta));
        const double cb = n.norm() > 0 ? std::clamp(n0.dot(n) / n.norm(), -1.0, 1.0) : 0.0;
        attrs.push_back({std::sqrt(1 - cb * cb), cb, eta, zeta});
      }
    if (attrs.size() < 11) {
      EXPECT_TRUE(isNaNRow(out[i]));
      continue;
    }
    const Eigen::VectorXd ref = E->E * slowSpinMap(attrs);
    for (int k = 0; k < 200; ++k) worst = std::max(worst, std::fabs(out[i].histogram[k] - ref[k]));
    ++checked;
  }
  ASSERT_GT(checked, 3);
  std::cout << "[ spin ] max |F - slow| / max|F| = " << worst / maxAbs(out) << "\n";
  EXPECT_LT(worst, 2e-5 * maxAbs(out));
}

TEST(SpinKDES, InvariantToRigidMotion) {
  auto cloud = syntheticCloud();
  auto normals = depthNormals(cloud);
  const auto T = someRigidMotion();
  Cloud::Ptr moved(new Cloud);
  pcl::transformPointCloud(*cloud, *moved, T);
  auto moved_normals = rotateNormals(*normals, T);
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> f;
  pcl::PointCloud<kdes::SpinKDESSignature200> o1, o2;
  f.setInputCloud(cloud);
  f.setInputNormals(normals);
  f.compute(o1);
  f.setInputCloud(moved);
  f.setInputNormals(moved_normals);
  f.compute(o2);
  ASSERT_GT(o1.size(), 0u);
  EXPECT_LT(maxAbsDiff(o1, o2), 1e-4 * maxAbs(o1));
}

// ---------------------------------------------------------------- KPCA shape

TEST(LocalKpca, SeriesPathMatchesExactEigenvalues) {
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0, 0.015);
  for (double gamma : {30.0, 100.0, 300.0, 1000.0, 3000.0}) {
    for (int n : {3, 40, 200}) {
      Eigen::Matrix3Xd P(3, n);
      for (int i = 0; i < n; ++i) P.col(i) << N(rng), N(rng), 0.3 * N(rng);
      kdes::core::LocalKpcaOptions o;
      float fast[50], exact[50];
      const int D = kdes::core::localKernelEigenvalues(P, gamma, o, fast);
      // Slow obvious reference: full eigen-decomposition of the n x n kernel matrix.
      Eigen::MatrixXd K(n, n);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) K(a, b) = std::exp(-gamma * (P.col(a) - P.col(b)).squaredNorm());
      Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues().reverse() / n;
      kdes::core::localKernelEigenvaluesExact(P, gamma, o, exact);
      for (int i = 0; i < 50; ++i) {
        const double ref = i < n ? std::max(0.0, ev[i]) : 0.0;
        EXPECT_NEAR(fast[i], ref, 2e-6) << "gamma " << gamma << " n " << n << " i " << i << " D " << D;
        EXPECT_NEAR(exact[i], ref, 1e-6);
      }
    }
  }
}

// The fast path's m x m solve deflates to absolute accuracy (m * 1e-10 * ||G||): against
// Eigen's full-precision solver on graded matrices like the moment matrices (eigenvalues
// falling geometrically), repeated eigenvalues, a diagonal matrix and tiny sizes.
TEST(LocalKpca, AbsoluteAccuracyEigensolverMatchesEigen) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Eigen::MatrixXd> cases;
  for (int m : {1, 2, 3, 10, 35, 56, 84})
    for (double grade : {1.0, 0.7, 0.3}) {
      Eigen::MatrixXd P(std::max(m, 200), m);
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < P.rows(); ++i) P(i, j) = U(rng) * std::pow(grade, j);
      cases.push_back(P.transpose() * P);
    }
  cases.push_back(Eigen::MatrixXd::Identity(20, 20) * 3.0);
  cases.push_back(Eigen::MatrixXd::Zero(5, 5));
  Eigen::VectorXd d(30);
  for (int i = 0; i < 30; ++i) d[i] = std::pow(0.5, i) * (i % 3 == 0 ? 1.0 : -1.0);
  cases.push_back(d.asDiagonal());
  Eigen::MatrixXd blocks = Eigen::MatrixXd::Zero(12, 12);  // two equal blocks: double eigenvalues
  Eigen::MatrixXd B = Eigen::MatrixXd::Random(6, 6);
  blocks.topLeftCorner(6, 6) = blocks.bottomRightCorner(6, 6) = B + B.transpose();
  cases.push_back(blocks);
  for (const Eigen::MatrixXd& G : cases) {
    Eigen::MatrixXd lower = G.triangularView<Eigen::Lower>();  // the solver must read only the lower triangle
    lower.triangularView<Eigen::StrictlyUpper>().setConstant(std::nan(""));
    Eigen::VectorXd fast = kdes::core::symmetricEigenvaluesAbsolute(lower);
    Eigen::VectorXd ref = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G).eigenvalues();
    ASSERT_EQ(fast.size(), ref.size());
    std::sort(fast.data(), fast.data() + fast.size());
    const double norm = G.cwiseAbs().rowwise().sum().maxCoeff();
    const double bound = G.rows() * 1e-10 * norm + 1e-13 * norm;
    for (int i = 0; i < ref.size(); ++i) EXPECT_NEAR(fast[i], ref[i], bound) << "m " << G.rows() << " i " << i;
  }
}

TEST(KPCAShape, InvariantToRotationAndZeroPadded) {
  auto cloud = syntheticCloud();
  Cloud::Ptr moved(new Cloud);
  pcl::transformPointCloud(*cloud, *moved, someRigidMotion());
  kdes::KPCAShape<pcl::PointXYZ> f;
  pcl::PointCloud<kdes::KPCAShapeSignature50> o1, o2;
  f.setInputCloud(cloud);
  f.compute(o1);
  f.setInputCloud(moved);
  f.compute(o2);
  ASSERT_GT(o1.size(), 0u);
  EXPECT_LT(maxAbsDiff(o1, o2), 1e-5);
  // Eigenvalues of K / n: descending, non-negative, summing to at most 1.
  for (const auto& s : o1) {
    if (isNaNRow(s)) continue;
    double sum = 0;
    for (int k = 0; k < 50; ++k) {
      EXPECT_GE(s.histogram[k], 0.f);
      if (k) {
        EXPECT_LE(s.histogram[k], s.histogram[k - 1] + 1e-6f);
      }
      sum += s.histogram[k];
    }
    EXPECT_LE(sum, 1.0 + 1e-4);
  }
  // A region of 7 points: 7 eigenvalues, then zeros.
  Cloud::Ptr few(new Cloud);
  for (int i = 0; i < 7; ++i) few->push_back(pcl::PointXYZ(0.004f * i, 0.0005f * i * i, 0.8f));
  pcl::PointCloud<kdes::KPCAShapeSignature50> o3;
  f.setInputCloud(few);
  f.compute(o3);
  ASSERT_EQ(o3.size(), 7u);
  EXPECT_GT(o3[0].histogram[6], 0.f);
  for (int k = 7; k < 50; ++k) EXPECT_EQ(o3[0].histogram[k], 0.f);
}

// ---------------------------------------------------------------- PCL semantics

template <typename F, typename Sig>
void expectThreeWaysAgree(F& f, const Cloud::Ptr& cloud, const std::function<void(F&)>& extra) {
  // Keypoints: every 5th valid point.
  auto subset = std::make_shared<pcl::Indices>();
  for (std::size_t i = 0; i < cloud->size(); i += 5)
    if (std::isfinite((*cloud)[i].z)) subset->push_back(static_cast<int>(i));
  auto all = std::make_shared<pcl::Indices>(cloud->size());
  std::iota(all->begin(), all->end(), 0);

  // (1) full cloud, all points, then subsample the output.
  pcl::PointCloud<Sig> full, way1, way2, way3;
  f.setInputCloud(cloud);
  extra(f);
  f.setIndices(all);
  f.compute(full);
  for (int i : *subset) way1.push_back(full[i]);
  // (2) sub-cloud with the full cloud as search surface.
  Cloud::Ptr sub(new Cloud);
  pcl::copyPointCloud(*cloud, *subset, *sub);
  F g;
  g.setInputCloud(sub);
  g.setSearchSurface(cloud);
  extra(g);
  g.compute(way2);
  // (3) full cloud with setIndices.
  f.setIndices(subset);
  f.compute(way3);
  ASSERT_EQ(way1.size(), subset->size());
  EXPECT_EQ(maxAbsDiff(way1, way2), 0.0);
  EXPECT_EQ(maxAbsDiff(way1, way3), 0.0);
}

TEST(CloudKDES, ThreeWaysOfChoosingPointsAgree) {
  auto cloud = syntheticCloud(36, 32);
  auto normals = depthNormals(cloud);
  {
    kdes::SizeKDES<pcl::PointXYZ> f;
    expectThreeWaysAgree<decltype(f), kdes::SizeKDESSignature50>(f, cloud, [](auto&) {});
  }
  {
    kdes::KPCAShape<pcl::PointXYZ> f;
    expectThreeWaysAgree<decltype(f), kdes::KPCAShapeSignature50>(f, cloud, [](auto&) {});
  }
  {
    kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> f;
    expectThreeWaysAgree<decltype(f), kdes::SpinKDESSignature200>(f, cloud,
                                                                  [&](auto& g) { g.setInputNormals(normals); });
  }
}

TEST(CloudKDES, IdenticalForAnyThreadCountAndRun) {
  auto cloud = syntheticCloud(80, 70);
  auto normals = depthNormals(cloud);
  for (unsigned t : {1u, 2u, 3u, 0u}) {
    kdes::SizeKDES<pcl::PointXYZ> s1, s2;
    kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> p1, p2;
    kdes::KPCAShape<pcl::PointXYZ> k1, k2;
    s1.setNumberOfThreads(1);
    s2.setNumberOfThreads(t);
    p1.setNumberOfThreads(1);
    p2.setNumberOfThreads(t);
    k1.setNumberOfThreads(1);
    k2.setNumberOfThreads(t);
    pcl::PointCloud<kdes::SizeKDESSignature50> a, b;
    pcl::PointCloud<kdes::SpinKDESSignature200> c, d;
    pcl::PointCloud<kdes::KPCAShapeSignature50> e, g;
    for (auto* f : {&s1, &s2}) f->setInputCloud(cloud);
    for (auto* f : {&p1, &p2}) f->setInputCloud(cloud), f->setInputNormals(normals);
    for (auto* f : {&k1, &k2}) f->setInputCloud(cloud);
    s1.compute(a), s2.compute(b), p1.compute(c), p2.compute(d), k1.compute(e), k2.compute(g);
    EXPECT_EQ(maxAbsDiff(a, b), 0.0) << t;
    EXPECT_EQ(maxAbsDiff(c, d), 0.0) << t;
    EXPECT_EQ(maxAbsDiff(e, g), 0.0) << t;
    s2.compute(b);  // second run of the same object
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
  }
}

// ---------------------------------------------------------------- degenerate input

TEST(CloudKDES, EmptyAllNaNIsolatedAndTooFewPoints) {
  pcl::PointCloud<kdes::SizeKDESSignature50> os;
  pcl::PointCloud<kdes::SpinKDESSignature200> op;
  pcl::PointCloud<kdes::KPCAShapeSignature50> ok;
  kdes::SizeKDES<pcl::PointXYZ> s;
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> p;
  kdes::KPCAShape<pcl::PointXYZ> k;
  // Empty cloud: initCompute fails, output empty.
  Cloud::Ptr empty(new Cloud);
  Normals::Ptr no_normals(new Normals);
  s.setInputCloud(empty);
  s.compute(os);
  EXPECT_EQ(os.size(), 0u);
  p.setInputCloud(empty);
  p.setInputNormals(no_normals);
  p.compute(op);
  EXPECT_EQ(op.size(), 0u);
  // All-NaN organized cloud: the default grid keeps no keypoint -> empty output; explicit
  // indices -> NaN rows and is_dense = false.
  Cloud::Ptr nan_cloud(new Cloud(40, 40, pcl::PointXYZ(kNaN, kNaN, kNaN)));
  auto nan_normals = depthNormals(nan_cloud);
  EXPECT_FALSE(nan_normals->is_dense);
  s.setInputCloud(nan_cloud);
  s.compute(os);
  EXPECT_EQ(os.size(), 0u);
  auto idx = std::make_shared<pcl::Indices>(pcl::Indices{0, 5, 100});
  s.setIndices(idx);
  s.compute(os);
  ASSERT_EQ(os.size(), 3u);
  EXPECT_TRUE(isNaNRow(os[1]));
  EXPECT_FALSE(os.is_dense);
  p.setInputCloud(nan_cloud);
  p.setInputNormals(nan_normals);
  p.setIndices(idx);
  p.compute(op);
  ASSERT_EQ(op.size(), 3u);
  EXPECT_TRUE(isNaNRow(op[2]));
  // Isolated points (unorganized, 20 cm apart): Spin and KPCA have too few neighbours
  // (NaN); the package Size definition still describes each (its distances to the others).
  Cloud::Ptr iso(new Cloud);
  for (int i = 0; i < 6; ++i) iso->push_back(pcl::PointXYZ(0.2f * i, 0.f, 1.f));
  Normals::Ptr iso_n(new Normals);
  for (int i = 0; i < 6; ++i) iso_n->push_back(pcl::Normal(0, 0, 1));
  kdes::SizeKDES<pcl::PointXYZ> s2;
  s2.setInputCloud(iso);
  s2.compute(os);
  ASSERT_EQ(os.size(), 6u);
  EXPECT_FALSE(isNaNRow(os[0]));
  EXPECT_TRUE(os.is_dense);
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> p2;
  p2.setInputCloud(iso);
  p2.setInputNormals(iso_n);
  p2.compute(op);
  ASSERT_EQ(op.size(), 6u);
  EXPECT_TRUE(isNaNRow(op[3]));
  EXPECT_FALSE(op.is_dense);
  kdes::KPCAShape<pcl::PointXYZ> k2;
  k2.setInputCloud(iso);
  k2.compute(ok);
  ASSERT_EQ(ok.size(), 6u);
  EXPECT_TRUE(isNaNRow(ok[0]));
  // Exactly the minimum (11 points within 5 cm) is described, one fewer is not.
  Cloud::Ptr blob(new Cloud);
  for (int i = 0; i < 11; ++i) blob->push_back(pcl::PointXYZ(0.003f * i, 0.f, 1.f));
  Normals::Ptr blob_n(new Normals);
  for (int i = 0; i < 11; ++i) blob_n->push_back(pcl::Normal(0, 0, 1));
  p2.setInputCloud(blob);
  p2.setInputNormals(blob_n);
  p2.compute(op);
  EXPECT_FALSE(isNaNRow(op[0]));
  p2.setMinPoints(12);
  p2.compute(op);
  EXPECT_TRUE(isNaNRow(op[0]));
  // Missing normals: no crash.
  p2.setInputNormals(Normals::Ptr());
  p2.compute(op);
  EXPECT_EQ(op.size(), 0u);
}

TEST(CloudKDES, DimensionMustMatchThePointType) {
  auto cloud = syntheticCloud();
  kdes::SizeKDES<pcl::PointXYZ> s;
  s.setInputCloud(cloud);
  s.setDimension(40);
  pcl::PointCloud<kdes::SizeKDESSignature50> out;
  s.compute(out);
  EXPECT_EQ(out.size(), 0u);  // initCompute failed ("configured dimension 40 ... 50")
  s.setDimension(50);
  s.compute(out);
  EXPECT_GT(out.size(), 0u);
}

TEST(CloudKDES, SignaturesRoundTripThroughPCD) {
  auto cloud = syntheticCloud();
  auto normals = depthNormals(cloud);
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> f;
  f.setInputCloud(cloud);
  f.setInputNormals(normals);
  pcl::PointCloud<kdes::SpinKDESSignature200> out, back;
  f.compute(out);
  kdes::test::TempDir dir;
  const std::string path = dir.str() + "/spin.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, out), 0);
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  EXPECT_EQ(maxAbsDiff(out, back), 0.0);
}

TEST(CloudKDES, ToLocalDescriptorsDropsNaNAndKeepsPixels) {
  auto cloud = syntheticCloud();
  auto normals = depthNormals(cloud);
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> f;
  f.setInputCloud(cloud);
  f.setInputNormals(normals);
  pcl::PointCloud<kdes::SpinKDESSignature200> out;
  f.compute(out);
  out[0].histogram[3] = kNaN;
  const kdes::LocalDescriptors ld = kdes::toLocalDescriptors(out, f);
  EXPECT_EQ(ld.size(), static_cast<int>(out.size()) - 1);
  EXPECT_EQ(ld.dim(), 200);
  EXPECT_EQ(ld.image_width, 64);
  EXPECT_EQ(ld.image_height, 56);
  const int px = f.getKeypointSurfaceIndices()[1];
  EXPECT_EQ(ld.positions(0, 0), px % 64);
  EXPECT_EQ(ld.positions(1, 0), px / 64);
  EXPECT_EQ(ld.values(0, 0), out[1].histogram[0]);
}

// ---------------------------------------------------------------- PCL conventions

// A k-d tree that counts its radius searches (from any thread) and can be told to find
// nothing: shows which search object the descriptors query.
class CountingKdTree : public pcl::search::KdTree<pcl::PointXYZ> {
 public:
  using Ptr = std::shared_ptr<CountingKdTree>;
  using pcl::search::KdTree<pcl::PointXYZ>::radiusSearch;
  int radiusSearch(const pcl::PointXYZ& p, double radius, pcl::Indices& idx, std::vector<float>& d2,
                   unsigned int max_nn = 0) const override {
    ++calls;
    if (find_nothing) {
      idx.clear();
      d2.clear();
      return 0;
    }
    return pcl::search::KdTree<pcl::PointXYZ>::radiusSearch(p, radius, idx, d2, max_nn);
  }
  mutable std::atomic<int> calls{0};
  bool find_nothing = false;
};

// The synthetic crop as an unorganized cloud of its finite points, with its normals.
std::pair<Cloud::Ptr, Normals::Ptr> unorganizedCrop() {
  auto cloud = syntheticCloud(40, 36);
  auto normals = depthNormals(cloud);
  Cloud::Ptr flat(new Cloud);
  Normals::Ptr flat_n(new Normals);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (std::isfinite((*cloud)[i].z) && (i % 3 == 0)) flat->push_back((*cloud)[i]), flat_n->push_back((*normals)[i]);
  return {flat, flat_n};
}

template <typename F, typename Sig, typename Extra>
void expectUserSearchMethodUsed(F& dflt, F& user, const Cloud::Ptr& cloud, Extra extra) {
  pcl::PointCloud<Sig> a, b;
  dflt.setInputCloud(cloud);
  extra(dflt);
  dflt.compute(a);
  CountingKdTree::Ptr tree(new CountingKdTree);
  user.setInputCloud(cloud);
  user.setSearchMethod(tree);
  extra(user);
  user.compute(b);
  ASSERT_EQ(a.size(), cloud->size());
  EXPECT_EQ(maxAbsDiff(a, b), 0.0);  // the default k-d tree and a user's give the same regions
  EXPECT_EQ(tree->calls.load(), static_cast<int>(cloud->size()));
  EXPECT_EQ(user.getSearchMethod(), tree);  // kept, not replaced
  tree->find_nothing = true;              // honoured: empty regions give NaN rows
  user.compute(b);
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_TRUE(isNaNRow(b[i])) << i;
  EXPECT_FALSE(b.is_dense);
}

TEST(CloudKDES, UnorganizedCloudUsesTheSearchMethodTheUserSets) {
  auto [cloud, normals] = unorganizedCrop();
  {
    kdes::KPCAShape<pcl::PointXYZ> a, b;
    expectUserSearchMethodUsed<decltype(a), kdes::KPCAShapeSignature50>(a, b, cloud, [](auto&) {});
  }
  {
    kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> a, b;
    expectUserSearchMethodUsed<decltype(a), kdes::SpinKDESSignature200>(
        a, b, cloud, [&, n = normals](auto& f) { f.setInputNormals(n); });
  }
  {
    kdes::SizeKDES<pcl::PointXYZ> a, b;
    expectUserSearchMethodUsed<decltype(a), kdes::SizeKDESSignature50>(
        a, b, cloud, [](auto& f) { f.setDefinition(kdes::SizeDefinition::Paper); });
  }
}

TEST(CloudKDES, DefaultSearchMethodFollowsTheSurface) {
  // Organized surface: an OrganizedNeighbor (never queried: regions are pixel windows),
  // also for an unorganized keypoint sub-cloud; an unorganized one then gets a k-d tree
  // again, so one object serves both kinds and matches fresh objects.
  auto organized = syntheticCloud(40, 36);
  auto [flat, flat_n] = unorganizedCrop();
  (void)flat_n;
  kdes::KPCAShape<pcl::PointXYZ> f, fresh_org, fresh_flat;
  pcl::PointCloud<kdes::KPCAShapeSignature50> a, b, c, d;
  f.setInputCloud(organized);
  f.compute(a);
  EXPECT_NE(dynamic_cast<pcl::search::OrganizedNeighbor<pcl::PointXYZ>*>(f.getSearchMethod().get()), nullptr);
  f.setInputCloud(flat);
  f.compute(b);
  EXPECT_NE(dynamic_cast<pcl::search::KdTree<pcl::PointXYZ>*>(f.getSearchMethod().get()), nullptr);
  fresh_org.setInputCloud(organized);
  fresh_org.compute(c);
  fresh_flat.setInputCloud(flat);
  fresh_flat.compute(d);
  EXPECT_EQ(maxAbsDiff(a, c), 0.0);
  EXPECT_EQ(maxAbsDiff(b, d), 0.0);
  // A keypoint sub-cloud of an organized surface: OrganizedNeighbor, no k-d tree.
  kdes::KPCAShape<pcl::PointXYZ> g;
  Cloud::Ptr sub(new Cloud);
  for (int i : {300, 400, 500}) sub->push_back((*organized)[i]);
  g.setInputCloud(sub);
  g.setSearchSurface(organized);
  g.compute(a);
  EXPECT_EQ(a.size(), 3u);
  EXPECT_NE(dynamic_cast<pcl::search::OrganizedNeighbor<pcl::PointXYZ>*>(g.getSearchMethod().get()), nullptr);
}

TEST(CloudKDES, GettersReturnWhatSettersSet) {
  kdes::SizeKDES<pcl::PointXYZ> s;
  s.setNumberOfThreads(3), s.setSeed(7), s.setGridStep(5), s.setWindowSize(21), s.setDenseGridByDefault(false);
  EXPECT_EQ(s.getNumberOfThreads(), 3u);
  EXPECT_EQ(s.getSeed(), 7u);
  EXPECT_EQ(s.getGridStep(), 5);
  EXPECT_EQ(s.getWindowSize(), 21);
  EXPECT_FALSE(s.getDenseGridByDefault());
  EXPECT_FALSE(s.getReferencePoint().has_value());
  s.setReferencePoint(Eigen::Vector3f(1, 2, 3));
  ASSERT_TRUE(s.getReferencePoint().has_value());
  EXPECT_EQ(*s.getReferencePoint(), Eigen::Vector3f(1, 2, 3));
  s.useCentroidReference();
  EXPECT_FALSE(s.getReferencePoint().has_value());
  s.setDefinition(kdes::SizeDefinition::Paper), s.setMaxPoints(9), s.setMinPoints(4), s.setGamma(2.5);
  s.setBasis(0.1, 0.7, 30), s.setDimension(20), s.setNormalization(kdes::core::KpcaNormalization::Paper);
  s.setTableStep(0.001);
  EXPECT_EQ(s.getDefinition(), kdes::SizeDefinition::Paper);
  EXPECT_EQ(s.getMaxPoints(), 9);
  EXPECT_EQ(s.getMinPoints(), 4);
  EXPECT_EQ(s.getGamma(), 2.5);
  double lo = 0, hi = 0;
  int n = 0;
  s.getBasis(lo, hi, n);
  EXPECT_EQ(lo, 0.1);
  EXPECT_EQ(hi, 0.7);
  EXPECT_EQ(n, 30);
  EXPECT_EQ(s.getDimension(), 20);
  EXPECT_EQ(s.getNormalization(), kdes::core::KpcaNormalization::Paper);
  EXPECT_EQ(s.getTableStep(), 0.001);
  EXPECT_EQ(s.getProjection(), nullptr);
  const auto size_e = kdes::SizeKDES<pcl::PointXYZ>().projection();
  s.setProjection(size_e);
  EXPECT_EQ(s.getProjection(), size_e);

  kdes::KPCAShape<pcl::PointXYZ> k;
  k.setGamma(11), k.setMaxPoints(150), k.setMinPoints(7), k.setDimension(30), k.setDivideByCount(false);
  k.setTolerance(1e-4), k.setMaxSeriesDegree(-1);
  EXPECT_EQ(k.getGamma(), 11);
  EXPECT_EQ(k.getMaxPoints(), 150);
  EXPECT_EQ(k.getMinPoints(), 7);
  EXPECT_EQ(k.getDimension(), 30);
  EXPECT_FALSE(k.getDivideByCount());
  EXPECT_EQ(k.getTolerance(), 1e-4);
  EXPECT_EQ(k.getMaxSeriesDegree(), -1);

  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> p;
  kdes::core::SpinKernelParams params;
  params.n_angles = 20;
  p.setMinPoints(3), p.setMaxPoints(0), p.setSkipInvalidNormals(true), p.setKernelParams(params);
  p.setDimension(100), p.setNormalization(kdes::core::KpcaNormalization::Paper);
  EXPECT_EQ(p.getMinPoints(), 3);
  EXPECT_EQ(p.getMaxPoints(), 0);
  EXPECT_TRUE(p.getSkipInvalidNormals());
  EXPECT_EQ(p.getKernelParams().n_angles, 20);
  EXPECT_EQ(p.getDimension(), 100);
  EXPECT_EQ(p.getNormalization(), kdes::core::KpcaNormalization::Paper);
  EXPECT_EQ(p.getProjection(), nullptr);
  p.usePaperRegion();
  EXPECT_EQ(p.getRadiusSearch(), 0.04);
  EXPECT_EQ(p.getMaxPoints(), 200);

  kdes::DepthNormalEstimation<pcl::PointXYZ> ne;
  ne.setHalfWindow(3), ne.setDepthBand(0.02), ne.setMinNeighbours(6), ne.setDepthQuantum(0.001);
  ne.setOrientation(kdes::NormalOrientation::TowardsSensor), ne.setNumberOfThreads(2);
  EXPECT_EQ(ne.getHalfWindow(), 3);
  EXPECT_EQ(ne.getDepthBand(), 0.02);
  EXPECT_EQ(ne.getMinNeighbours(), 6);
  EXPECT_EQ(ne.getDepthQuantum(), 0.001);
  EXPECT_EQ(ne.getOrientation(), kdes::NormalOrientation::TowardsSensor);
  EXPECT_EQ(ne.getNumberOfThreads(), 2u);
}

TEST(CloudKDES, BaseGivesNaNRowsForInvalidKeypoints) {
  // Explicit indices on an unorganized cloud, some at NaN points: those output positions
  // are NaN rows with surface index -1, the others are described; is_dense false.
  auto [cloud, normals] = unorganizedCrop();
  Cloud::Ptr c(new Cloud(*cloud));
  Normals::Ptr n(new Normals(*normals));
  for (int i : {2, 9}) (*c)[i].x = (*c)[i].y = (*c)[i].z = kNaN;
  auto idx = std::make_shared<pcl::Indices>(pcl::Indices{1, 2, 40, 9, 60});
  auto check = [&](auto& f, const auto& out) {
    ASSERT_EQ(out.size(), 5u);
    EXPECT_FALSE(out.is_dense);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const bool invalid = i == 1 || i == 3;
      EXPECT_EQ(isNaNRow(out[i]), invalid) << typeid(f).name() << " " << i;
      EXPECT_EQ(f.getKeypointSurfaceIndices()[i] < 0, invalid) << i;
      EXPECT_EQ(f.getKeypointIndices()[i], (*idx)[i]);
    }
  };
  kdes::SizeKDES<pcl::PointXYZ> s;
  kdes::KPCAShape<pcl::PointXYZ> k;
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> p;
  pcl::PointCloud<kdes::SizeKDESSignature50> os;
  pcl::PointCloud<kdes::KPCAShapeSignature50> ok;
  pcl::PointCloud<kdes::SpinKDESSignature200> op;
  s.setInputCloud(c), s.setIndices(idx), s.compute(os), check(s, os);
  k.setInputCloud(c), k.setIndices(idx), k.compute(ok), check(k, ok);
  p.setInputCloud(c), p.setInputNormals(n), p.setIndices(idx), p.compute(op), check(p, op);
}

// ---------------------------------------------------------------- normals

TEST(DepthNormalEstimation, AgreesWithPCLOnASmoothSurfaceAndOrientsAwayFromSensor) {
  auto cloud = syntheticCloud(64, 56, false);
  auto ours = depthNormals(cloud);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setKSearch(60);
  Normals pcl_n;
  ne.compute(pcl_n);
  int n = 0;
  double worst_deg = 0, sum_deg = 0;
  for (int r = 8; r < 48; ++r)
    for (int c = 14; c < 56; ++c) {  // away from the background step
      const auto& a = (*ours)(c, r);
      const auto& b = pcl_n(c, r);
      const Eigen::Vector3f p = (*cloud)(c, r).getVector3fMap();
      ASSERT_TRUE(std::isfinite(a.normal_x));
      EXPECT_GE(a.getNormalVector3fMap().dot(p), 0.f);  // away from the sensor
      EXPECT_LE(b.getNormalVector3fMap().dot(p), 0.f);  // PCL: towards the viewpoint
      const double cosang = std::fabs(a.getNormalVector3fMap().dot(b.getNormalVector3fMap()));
      const double deg = std::acos(std::min(1.0, cosang)) * 180 / M_PI;
      worst_deg = std::max(worst_deg, deg);
      sum_deg += deg;
      ++n;
    }
  std::cout << "[ normals ] angle to pcl::NormalEstimation (k = 60): mean " << sum_deg / n << " deg, worst "
            << worst_deg << " deg\n";
  EXPECT_LT(sum_deg / n, 3.0);
  EXPECT_LT(worst_deg, 15.0);
  kdes::DepthNormalEstimation<pcl::PointXYZ> towards;
  towards.setOrientation(kdes::NormalOrientation::TowardsSensor);
  towards.setInputCloud(cloud);
  Normals t;
  towards.compute(t);
  EXPECT_FLOAT_EQ(t(20, 20).normal_x, -(*ours)(20, 20).normal_x);
  // Unorganized input is refused.
  Cloud::Ptr flat(new Cloud(*cloud));
  flat->width = static_cast<std::uint32_t>(flat->size());
  flat->height = 1;
  towards.setInputCloud(flat);
  towards.compute(t);
  EXPECT_EQ(t.size(), 0u);
}
