// The vectorised kernels of the cloud descriptors' speed pass against slow obvious
// implementations written here. Each fast kernel keeps the scalar operation order, so the
// comparisons are exact (bit for bit):
//  - core::BandWindowGrid (DepthNormalEstimation's window moments, four centres per call)
//  - DepthNormalEstimation against the original per-pixel loop (normals, curvature), for
//    every pixel in order and for a scattered index set
//  - core::scanRegion (the region gather of Size/KPCA/Spin) against the sqrt test
//  - core::IndexSampler (Sorted) reused against core::sampleWithoutReplacement
//  - core::spinAttributes against core::spinAttribute
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "kdes/core/region_scan.h"
#include "kdes/core/sampling.h"
#include "kdes/core/spin_kernel.h"
#include "kdes/core/window_moments.h"
#include "kdes/features/depth_normals.h"
#include "test_utils.h"

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// An organized W x H cloud of a bumpy surface at ~0.8 m with a depth step, some NaN,
// depths rounded to mm (band-boundary ties occur, as on real depth maps).
pcl::PointCloud<pcl::PointXYZ>::Ptr randomCloud(int W, int H, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>(W, H));
  for (int r = 0; r < H; ++r)
    for (int col = 0; col < W; ++col) {
      auto& p = (*c)(col, r);
      if (u(rng) < 0.08) {
        p.x = p.y = p.z = kNaN;
        continue;
      }
      double z = 0.8 + 0.03 * std::sin(0.2 * col) * std::cos(0.17 * r) +
                 (col > W / 2 ? 0.05 : 0.0) + 0.002 * u(rng);
      z = std::round(z * 1000) / 1000;
      p.x = static_cast<float>((col - W / 2.0) * z / 570.3);
      p.y = static_cast<float>((r - H / 2.0) * z / 570.3);
      p.z = static_cast<float>(z);
    }
  c->is_dense = false;
  return c;
}

// The window moments exactly as DepthNormalEstimation computed them before the speed pass.
kdes::core::WindowMoments slowMoments(const pcl::PointCloud<pcl::PointXYZ>& cloud, int r0, int c0,
                                      int w, double band_fraction) {
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  const auto& c = cloud(c0, r0);
  const double cz = c.z, band = cz * band_fraction;
  kdes::core::WindowMoments m;
  for (int r = std::max(0, r0 - w); r <= std::min(H - 1, r0 + w); ++r)
    for (int cc = std::max(0, c0 - w); cc <= std::min(W - 1, c0 + w); ++cc) {
      const auto& q = cloud(cc, r);
      if (std::fabs(double(q.z) - cz) < band) {
        const double dx = double(q.x) - c.x, dy = double(q.y) - c.y, dz = double(q.z) - c.z;
        m.sx += dx, m.sy += dy, m.sz += dz;
        m.xx += dx * dx, m.xy += dx * dy, m.xz += dx * dz, m.yy += dy * dy, m.yz += dy * dz,
            m.zz += dz * dz;
        ++m.n;
      }
    }
  return m;
}

void expectSame(const kdes::core::WindowMoments& a, const kdes::core::WindowMoments& b,
                const char* what) {
  EXPECT_EQ(a.n, b.n) << what;
  const double va[9] = {a.sx, a.sy, a.sz, a.xx, a.xy, a.xz, a.yy, a.yz, a.zz};
  const double vb[9] = {b.sx, b.sy, b.sz, b.xx, b.xy, b.xz, b.yy, b.yz, b.zz};
  for (int k = 0; k < 9; ++k)
    EXPECT_TRUE(sameBits(va[k], vb[k]))
        << what << " moment " << k << ": " << va[k] << " vs " << vb[k];
}

TEST(BandWindowGrid, FourLaneMomentsEqualTheSlowLoopBitForBit) {
  for (int w : {1, 5}) {
    const int W = 37, H = 23;
    const auto cloud = randomCloud(W, H, 7u + static_cast<unsigned>(w));
    kdes::core::BandWindowGrid g(W, H, w);
    for (int k = 0; k < W * H; ++k)
      g.set(static_cast<std::size_t>(k), cloud->points[k].x, cloud->points[k].y, cloud->points[k].z,
            cloud->points[k].z);
    int checked = 0;
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        const int lanes = std::min(4, W - c);
        kdes::core::WindowMoments fast[4];
        g.moments(r, c, lanes, 0.01, fast);
        for (int l = 0; l < lanes; ++l) {
          if (!std::isfinite(cloud->at(c + l, r).z)) continue;
          expectSame(fast[l], slowMoments(*cloud, r, c + l, w, 0.01), "4-lane");
          kdes::core::WindowMoments one;
          g.momentsScalar(r, c + l, 0.01, one);
          expectSame(one, fast[l], "scalar");
          ++checked;
        }
      }
    EXPECT_GT(checked, W * H * 3);  // most centres valid; borders and clipped windows included
  }
  EXPECT_THROW(kdes::core::BandWindowGrid(0, 5, 5), std::invalid_argument);
}

// The normals exactly as DepthNormalEstimation computed them before the speed pass.
pcl::Normal slowNormal(const pcl::PointCloud<pcl::PointXYZ>& cloud, int pix) {
  const int W = static_cast<int>(cloud.width);
  pcl::Normal out;
  out.normal_x = out.normal_y = out.normal_z = out.curvature = kNaN;
  const auto& c = cloud[pix];
  if (!std::isfinite(c.z) || !(c.z > 0)) return out;
  const auto m = slowMoments(cloud, pix / W, pix % W, 5, 0.01);
  const int n = m.n;
  if (n < 4) return out;
  double xx = m.xx, xy = m.xy, xz = m.xz, yy = m.yy, yz = m.yz, zz = m.zz;
  const double mx = m.sx / n, my = m.sy / n, mz = m.sz / n;
  xx -= n * mx * mx, xy -= n * mx * my, xz -= n * mx * mz;
  yy -= n * my * my, yz -= n * my * mz, zz -= n * mz * mz;
  Eigen::Matrix3d C;
  C << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d& e = es.eigenvalues();
  if (es.info() != Eigen::Success || !(e[1] - e[0] > 1e-4 * std::fabs(e[2]))) es.compute(C);
  Eigen::Vector3d nv = es.eigenvectors().col(0);
  if (nv.dot(Eigen::Vector3d(c.x, c.y, c.z)) < 0) nv = -nv;
  const Eigen::Vector3d ev = es.eigenvalues();
  const double sum = ev.sum();
  out.normal_x = static_cast<float>(nv.x());
  out.normal_y = static_cast<float>(nv.y());
  out.normal_z = static_cast<float>(nv.z());
  out.curvature = sum > 0 ? static_cast<float>(std::max(0.0, ev[0]) / sum) : 0.f;
  return out;
}

void expectSameNormal(const pcl::Normal& a, const pcl::Normal& b, int pix) {
  const float va[4] = {a.normal_x, a.normal_y, a.normal_z, a.curvature};
  const float vb[4] = {b.normal_x, b.normal_y, b.normal_z, b.curvature};
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(sameBits(va[k], vb[k]) || (std::isnan(va[k]) && std::isnan(vb[k])))
        << "pixel " << pix << " value " << k << ": " << va[k] << " vs " << vb[k];
}

TEST(DepthNormalEstimation, EqualsThePerPixelLoopBitForBitInAnyIndexOrder) {
  const auto cloud = randomCloud(53, 41, 3u);
  kdes::DepthNormalEstimation<pcl::PointXYZ> ne;
  ne.setInputCloud(cloud);
  ne.setNumberOfThreads(2);
  pcl::PointCloud<pcl::Normal> all;
  ne.compute(all);
  ASSERT_EQ(all.size(), cloud->size());
  int finite = 0;
  for (int pix = 0; pix < static_cast<int>(cloud->size()); ++pix) {
    expectSameNormal(all[pix], slowNormal(*cloud, pix), pix);
    finite += std::isfinite(all[pix].normal_x);
  }
  EXPECT_GT(finite, static_cast<int>(cloud->size()) * 3 / 4);
  // Scattered indices (runs of 1..5 consecutive pixels, row wraps, repeats): same values.
  pcl::IndicesPtr idx(new pcl::Indices);
  std::mt19937 rng(5);
  for (int p = 0; p < static_cast<int>(cloud->size());) {
    const int run = 1 + static_cast<int>(rng() % 5);
    for (int k = 0; k < run && p + k < static_cast<int>(cloud->size()); ++k) idx->push_back(p + k);
    if (rng() % 7 == 0) idx->push_back(p);
    p += run + static_cast<int>(rng() % 4);
  }
  ne.setIndices(idx);
  pcl::PointCloud<pcl::Normal> some;
  ne.compute(some);
  ASSERT_EQ(some.size(), idx->size());
  for (std::size_t i = 0; i < idx->size(); ++i)
    expectSameNormal(some[i], all[(*idx)[i]], (*idx)[i]);
}

TEST(RegionScan, EqualsTheSquareRootTestIncludingTheBoundary) {
  const int W = 45, H = 38;
  auto cloud = randomCloud(W, H, 11u);
  kdes::core::RegionScanGrid g;
  g.width = W, g.height = H;
  g.x.resize(W * H), g.y.resize(W * H), g.z.resize(W * H);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const auto& q = (*cloud)(c, r);
      g.x[c * H + r] = q.x, g.y[c * H + r] = q.y, g.z[c * H + r] = q.z;
    }
  std::mt19937 rng(2);
  int boundary = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int c0 = static_cast<int>(rng() % W), r0 = static_cast<int>(rng() % H);
    const auto& p = (*cloud)(c0, r0);
    if (!std::isfinite(p.z)) continue;
    const double p0[3] = {p.x, p.y, p.z};
    // Radii equal to the exact distance of some point (ties on the boundary), or generic.
    double rad = 0.004 + 0.02 * (trial % 5);
    if (trial % 3 == 0) {
      const auto& q = (*cloud)((c0 + 3) % W, r0);
      if (std::isfinite(q.z)) {
        const double dx = double(q.x) - p0[0], dy = double(q.y) - p0[1], dz = double(q.z) - p0[2];
        rad = std::sqrt(dx * dx + dy * dy + dz * dz);
        ++boundary;
      }
    }
    const int cmin = std::max(0, c0 - 19), cmax = std::min(W - 1, c0 + 21);
    const int rmin = std::max(0, r0 - 19), rmax = std::min(H - 1, r0 + 21);
    std::vector<int> region, slow_region;
    std::vector<float> d2, slow_d2;
    kdes::core::scanRegion(g, p0, rad, cmin, cmax, rmin, rmax, region, d2);
    for (int c = cmin; c <= cmax; ++c)
      for (int r = rmin; r <= rmax; ++r) {
        const auto& q = (*cloud)(c, r);
        const double dx = double(q.x) - p0[0], dy = double(q.y) - p0[1], dz = double(q.z) - p0[2];
        const double s = dx * dx + dy * dy + dz * dz;
        if (std::sqrt(s) < rad)
          slow_region.push_back(r * W + c), slow_d2.push_back(static_cast<float>(s));
      }
    EXPECT_EQ(region, slow_region) << "trial " << trial;
    ASSERT_EQ(d2.size(), slow_d2.size());
    for (std::size_t k = 0; k < d2.size(); ++k) EXPECT_TRUE(sameBits(d2[k], slow_d2[k]));
  }
  EXPECT_GT(boundary, 5);
}

TEST(IndexSampler, SortedReuseEqualsOneShotSample) {
  kdes::core::IndexSampler sampler(kdes::core::SampleMode::Sorted);
  std::vector<int> out;
  std::mt19937 rng(9);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = static_cast<int>(rng() % 1500), k = static_cast<int>(rng() % 300) - 5;
    const std::uint64_t seed = kdes::core::deriveSeed(20111, static_cast<std::uint64_t>(trial));
    sampler.sample(n, k, seed, out);
    EXPECT_EQ(out, kdes::core::sampleWithoutReplacement(n, k, seed)) << "n " << n << " k " << k;
  }
}

TEST(SpinAttributes, EqualSpinAttributeBitForBit) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 70);
    Eigen::Vector3d n0(g(rng), g(rng), g(rng));
    if (trial % 5 == 0)
      n0.setZero();  // a missing keypoint normal
    else
      n0.normalize();
    const Eigen::Vector3f p0f(0.1f * static_cast<float>(g(rng)), 0.1f * static_cast<float>(g(rng)),
                              0.8f);
    std::vector<float> P(3 * n), N(3 * n);
    for (int k = 0; k < n; ++k) {
      for (int d = 0; d < 3; ++d) P[3 * k + d] = p0f[d] + 0.03f * static_cast<float>(g(rng));
      Eigen::Vector3f nk(static_cast<float>(g(rng)), static_cast<float>(g(rng)),
                         static_cast<float>(g(rng)));
      if (k % 7 == 3)
        nk.setZero();  // a missing neighbour normal
      else if (k % 11 == 5)
        nk = n0.cast<float>();  // parallel: cos clamps at 1
      else
        nk.normalize();
      for (int d = 0; d < 3; ++d) N[3 * k + d] = nk[d];
    }
    const double c0[3] = {p0f.x(), p0f.y(), p0f.z()}, m0[3] = {n0.x(), n0.y(), n0.z()};
    kdes::core::SpinAttributes fast;
    kdes::core::spinAttributes(c0, m0, P.data(), N.data(), n, fast);
    ASSERT_EQ(fast.size(), n);
    for (int k = 0; k < n; ++k) {
      const auto a = kdes::core::spinAttribute(
          p0f.cast<double>(), n0, Eigen::Vector3d(P[3 * k], P[3 * k + 1], P[3 * k + 2]),
          Eigen::Vector3d(N[3 * k], N[3 * k + 1], N[3 * k + 2]));
      EXPECT_TRUE(sameBits(a.sin_beta, fast.sin_beta[k])) << k;
      EXPECT_TRUE(sameBits(a.cos_beta, fast.cos_beta[k])) << k;
      EXPECT_TRUE(sameBits(a.eta, fast.eta[k])) << k;
      EXPECT_TRUE(sameBits(a.zeta, fast.zeta[k])) << k;
    }
  }
}

}  // namespace
