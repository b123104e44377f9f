// Maths and behaviour of the dense image kernel descriptors: agreement with slow obvious
// implementations of the match kernels, invariances, input handling, real frames.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <thread>

#include "kdes/core/basis.h"
#include "kdes/core/dense_grid.h"
#include "kdes/image/color_kdes.h"
#include "kdes/image/gradient_kdes.h"
#include "kdes/image/lbp_kdes.h"
#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

using namespace kdes;
using namespace kdes::image;

namespace {

cv::Mat randomDepth(int w, int h, unsigned seed, double missing = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  cv::Mat d(h, w, CV_16UC1);
  // A smooth surface plus noise, in mm, with some missing readings.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v = 800 + 150 * std::sin(0.21 * x + 0.1 * seed) * std::cos(0.17 * y) + 20 * u(rng);
      d.at<std::uint16_t>(y, x) = u(rng) < missing ? 0 : static_cast<std::uint16_t>(v);
    }
  return d;
}

cv::Mat randomColor(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  cv::Mat c(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k)
        c.at<cv::Vec3b>(y, x)[k] = static_cast<unsigned char>(
            std::clamp(128 + 90 * std::sin(0.13 * x * (k + 1) + 0.2 * y + seed) + static_cast<int>(rng() % 40) - 20, 0.0, 255.0));
  return c;
}

double relMaxDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// ---- A slow obvious gradient kernel descriptor front end (filters, weights) ----
struct PixelGradients {
  std::vector<double> ox, oy, w;  // one patch (16 x 16 image), column-major pixel order
};

PixelGradients slowGradients(const cv::Mat& depth_mm) {
  const int H = depth_mm.rows, W = depth_mm.cols;
  double G[5][5], GX[5][5], GY[5][5], s = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) s += G[i][j] = std::exp(-((i - 2) * (i - 2) + (j - 2) * (j - 2)) / (2 * 0.8 * 0.8));
  double sx = 0, sy = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      G[i][j] /= s;
    }
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const int l = std::max(j - 1, 0), r = std::min(j + 1, 4), u = std::max(i - 1, 0), d = std::min(i + 1, 4);
      GX[i][j] = (G[i][r] - G[i][l]) / (r - l);
      GY[i][j] = (G[d][j] - G[u][j]) / (d - u);
      sx += std::abs(GX[i][j]), sy += std::abs(GY[i][j]);
    }
  PixelGradients p;
  std::vector<double> mag;
  for (int x = 0; x < W; ++x)
    for (int y = 0; y < H; ++y) {
      double gx = 0, gy = 0;
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) {
          const int yy = y + i - 2, xx = x + j - 2;
          const double v = (yy < 0 || yy >= H || xx < 0 || xx >= W) ? 0.0 : depth_mm.at<std::uint16_t>(yy, xx) / 1000.0;
          gx += 2 * GX[i][j] / sx * v, gy += 2 * GY[i][j] / sy * v;
        }
      const double m = std::max(std::hypot(gx, gy), 1e-5);
      p.ox.push_back(gx / m), p.oy.push_back(gy / m), mag.push_back(m);
    }
  double n = 0;
  for (double m : mag) n += m * m;
  for (double m : mag) p.w.push_back(m / std::max(std::sqrt(n), 0.8));
  return p;
}

// r(j + 100 k) = sum_z w_z exp(-5 ||o_z - b_j||^2) exp(-3 ||pos_z - s_k||^2), by brute force.
Eigen::VectorXd slowGradientMap(const PixelGradients& p) {
  const Eigen::VectorXd g = core::linspace(-1, 1, 10), s = core::linspace(0, 1, 5);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(2500);
  for (int z = 0; z < 256; ++z) {
    const double py = (z % 16) / 16.0, px = (z / 16) / 16.0;
    for (int k = 0; k < 25; ++k) {
      const double ks = std::exp(-3 * (std::pow(py - s[k % 5], 2) + std::pow(px - s[k / 5], 2)));
      for (int j = 0; j < 100; ++j)
        r[j + 100 * k] += p.w[static_cast<std::size_t>(z)] * ks *
                          std::exp(-5 * (std::pow(p.ox[static_cast<std::size_t>(z)] - g[j % 10], 2) +
                                         std::pow(p.oy[static_cast<std::size_t>(z)] - g[j / 10], 2)));
    }
  }
  return r;
}

// The continuous match kernel sum_{z, z'} w w' k_o(o, o') k_s(pos, pos').
double slowMatchKernel(const PixelGradients& a, const PixelGradients& b) {
  double k = 0;
  for (int z = 0; z < 256; ++z)
    for (int q = 0; q < 256; ++q) {
      const double dy = (z % 16 - q % 16) / 16.0, dx = (z / 16 - q / 16) / 16.0;
      const double dox = a.ox[static_cast<std::size_t>(z)] - b.ox[static_cast<std::size_t>(q)];
      const double doy = a.oy[static_cast<std::size_t>(z)] - b.oy[static_cast<std::size_t>(q)];
      k += a.w[static_cast<std::size_t>(z)] * b.w[static_cast<std::size_t>(q)] * std::exp(-5 * (dox * dox + doy * doy)) *
           std::exp(-3 * (dx * dx + dy * dy));
    }
  return k;
}

}  // namespace

// ---------------------------------------------------------------- approximation
// Package projection: F_P . F_Q = r_P^T E^T E r_Q, E^T E the projector on the top 200
// eigenvectors of the centred basis Gram. It approximates the finite-basis match kernel
// with the basis mean removed, r_P^T H r_Q (H = I - 11^T/N), on random 16 x 16 patches.
TEST(GradientKDES, InnerProductsApproximateFiniteBasisMatchKernel) {
  const GradientKDES g;
  const int n = 6;
  std::vector<Eigen::VectorXd> F, r;
  for (int i = 0; i < n; ++i) {
    const cv::Mat d = randomDepth(16, 16, 100 + i);
    const LocalDescriptors out = g.compute(d, cv::Mat());
    ASSERT_EQ(out.size(), 1);
    F.push_back(out.values.col(0).cast<double>());
    r.push_back(slowGradientMap(slowGradients(d)));
    r.back().array() -= r.back().mean();
  }
  double worst = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double exact = r[i].dot(r[j]), approx = F[i].dot(F[j]);
      worst = std::max(worst, std::abs(exact - approx) / (r[i].norm() * r[j].norm()));
    }
  std::cout << "package: max |F.F - r'Hr| / (|Hr||Hr|) = " << worst << "\n";
  EXPECT_LT(worst, 5e-3);  // measured 2.4e-3: the energy of Hr beyond the top 200 components
}

// Paper projection (Lambda^-1/2 V^T of the uncentred Gram, all 2500 components): F_P . F_Q
// = r_P^T K^-1 r_Q, the Nystrom approximation of the continuous match kernel.
TEST(GradientKDES, PaperNormalisationApproximatesContinuousMatchKernel) {
  GradientKDESParams p;
  p.normalization = core::KpcaNormalization::Paper;
  p.dim = 2500;
  const GradientKDES full(p);
  p.dim = 200;
  const GradientKDES cut(p);
  const int n = 5;
  std::vector<PixelGradients> px;
  std::vector<Eigen::VectorXd> F, F200;
  for (int i = 0; i < n; ++i) {
    const cv::Mat d = randomDepth(16, 16, 200 + i);
    px.push_back(slowGradients(d));
    F.push_back(full.compute(d).values.col(0).cast<double>());
    F200.push_back(cut.compute(d).values.col(0).cast<double>());
  }
  double worst = 0, worst200 = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const double k = slowMatchKernel(px[i], px[j]);
      const double norm = std::sqrt(slowMatchKernel(px[i], px[i]) * slowMatchKernel(px[j], px[j]));
      worst = std::max(worst, std::abs(F[i].dot(F[j]) - k) / norm);
      worst200 = std::max(worst200, std::abs(F200[i].dot(F200[j]) - k) / norm);
    }
  std::cout << "paper: max |F.F - K| / sqrt(K_PP K_QQ) = " << worst << " (2500 dims), " << worst200 << " (200 dims)\n";
  EXPECT_LT(worst, 1e-2);
  EXPECT_LT(worst200, 0.1);
}

// ---------------------------------------------------------------- fast path = definition
TEST(ImageKDES, FastPathEqualsProjectionOfRawMaps) {
  const cv::Mat depth = randomDepth(61, 47, 1, 0.1), color = randomColor(61, 47, 2);
  const GradientKDES g;
  const LBPKDES l;
  for (const cv::Mat& im : {depth, color}) {
    EXPECT_LT(relMaxDiff(g.compute(im).values.cast<double>(), g.projection().E * g.rawKernelMaps(im)), 2e-5);
    EXPECT_LT(relMaxDiff(l.compute(im).values.cast<double>(), l.projection().E * l.rawKernelMaps(im)), 2e-5);
  }
  for (auto v : {ColorVariant::RGB, ColorVariant::NormalizedRGB}) {
    ColorKDESParams cp;
    cp.variant = v;
    const ColorKDES c(cp);
    EXPECT_LT(relMaxDiff(c.compute(color).values.cast<double>(), c.projection().E * c.rawKernelMaps(color)), 2e-5);
  }
  // The dense path (an explicit projection) computes the same.
  GradientKDES gd;
  gd.setProjection(g.projection().E);
  EXPECT_LT(relMaxDiff(gd.compute(depth).values.cast<double>(), g.compute(depth).values.cast<double>()), 2e-5);
  LBPKDES ld;
  ld.setProjection(l.projection().E);
  EXPECT_LT(relMaxDiff(ld.compute(color).values.cast<double>(), l.compute(color).values.cast<double>()), 2e-5);
  EXPECT_THROW(gd.setProjection(Eigen::MatrixXd::Zero(10, 99)), std::invalid_argument);
}

TEST(ImageKDES, DimensionsAndDefaults) {
  EXPECT_EQ(GradientKDES().basisSize(), 2500);
  EXPECT_EQ(LBPKDES().basisSize(), 6400);
  EXPECT_EQ(ColorKDES().basisSize(), 3125);
  EXPECT_EQ(GradientKDES().projection().dim(), 200);
  EXPECT_EQ(LBPKDES().projection().dim(), 200);
  EXPECT_EQ(ColorKDES().projection().dim(), 200);
}

// ---------------------------------------------------------------- properties
TEST(GradientKDES, ConstantDepthHasZeroWeightAwayFromTheBorder) {
  const cv::Mat d(48, 48, CV_16UC1, cv::Scalar(1000));
  const GradientKDES g;
  const Eigen::MatrixXd R = g.rawKernelMaps(d);
  const auto patches = core::denseGrid(48, 48);
  ASSERT_EQ(R.cols(), 25);
  // Zero gradient: magnitude at the 1e-5 floor, o = (0, 0), weight 1e-5 / 0.8 per pixel.
  PixelGradients flat;
  for (int z = 0; z < 256; ++z) flat.ox.push_back(0), flat.oy.push_back(0), flat.w.push_back(1e-5 / 0.8);
  const Eigen::VectorXd floor_map = slowGradientMap(flat);
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const bool touches = patches[i].x == 0 || patches[i].y == 0 || patches[i].x == 32 || patches[i].y == 32;
    const Eigen::VectorXd r = R.col(static_cast<Eigen::Index>(i));
    if (touches) EXPECT_GT(r.norm(), 1.0) << i;  // the zero padding makes edges at the image border
    else EXPECT_LT((r - floor_map).norm(), 1e-6 * floor_map.norm()) << i;
  }
}

// Rotating the image by 180 degrees negates every gradient: orientation basis index
// (ix, iy) -> (9 - ix, 9 - iy), j -> 99 - j, and the grid maps patch p to patch N-1-p.
// (A flat spatial kernel isolates the orientation part.)
TEST(GradientKDES, Rotation180MapsOrientations) {
  GradientKDESParams p;
  p.gamma_s = 1e-12;
  const GradientKDES g(p);
  const cv::Mat d = randomDepth(48, 40, 7);  // (W - 16) and (H - 16) multiples of 8: symmetric grid
  cv::Mat r;
  cv::rotate(d, r, cv::ROTATE_180);
  const Eigen::MatrixXd A = g.rawKernelMaps(d), B = g.rawKernelMaps(r);
  ASSERT_EQ(A.cols(), B.cols());
  const Eigen::Index N = A.cols();
  double err = 0;
  for (Eigen::Index q = 0; q < N; ++q)
    for (int k = 0; k < 25; ++k)
      for (int j = 0; j < 100; ++j) err = std::max(err, std::abs(A(j + 100 * k, q) - B(99 - j + 100 * k, N - 1 - q)));
  EXPECT_LT(err, 1e-9 * A.cwiseAbs().maxCoeff());
  // And the orientation content really changed (the mapping is not trivial).
  EXPECT_GT((A - B).cwiseAbs().maxCoeff(), 1e-3 * A.cwiseAbs().maxCoeff());
}

TEST(LBPKDES, ConstantPatchHasZeroWeight) {
  const cv::Mat d(48, 48, CV_16UC1, cv::Scalar(1200));
  const LBPKDES l;
  const LocalDescriptors out = l.compute(d);
  const auto patches = core::denseGrid(48, 48);
  ASSERT_EQ(out.size(), 25);
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const bool touches = patches[i].x == 0 || patches[i].y == 0 || patches[i].x == 32 || patches[i].y == 32;
    const double n = out.values.col(static_cast<Eigen::Index>(i)).norm();
    if (touches) EXPECT_GT(n, 0.1) << i;  // zero padding at the image border makes contrast
    else EXPECT_EQ(n, 0.0) << i;
  }
  cv::Mat pat, sd;
  LBPKDES::patterns(cv::Mat(5, 5, CV_64FC1, cv::Scalar(0.5)), pat, sd);
  EXPECT_EQ(pat.at<std::uint8_t>(2, 2), 255);  // every neighbour >= centre
  EXPECT_EQ(sd.at<double>(2, 2), 0.0);
  EXPECT_EQ(pat.at<std::uint8_t>(0, 0), 16 + 64 + 128);  // only right, bottom, bottom-right inside
}

TEST(ColorKDES, UniformPatchDependsOnlyOnTheColour) {
  const ColorKDES c;
  const cv::Scalar bgr(30, 140, 200);
  const LocalDescriptors a = c.compute(cv::Mat(56, 64, CV_8UC3, bgr)), b = c.compute(cv::Mat(48, 48, CV_8UC3, bgr));
  const LocalDescriptors o = c.compute(cv::Mat(48, 48, CV_8UC3, cv::Scalar(200, 140, 30)));
  ASSERT_GT(a.size(), 1);
  for (int i = 0; i < a.size(); ++i) EXPECT_LT((a.values.col(i) - a.values.col(0)).norm(), 1e-6 * a.values.col(0).norm());
  EXPECT_LT((a.values.col(0) - b.values.col(0)).norm(), 1e-6 * a.values.col(0).norm());
  EXPECT_GT((o.values.col(0) - b.values.col(0)).norm(), 0.1 * b.values.col(0).norm());
  // And equals E times the obvious map: k_c(c, b_t) times the patch mean of the spatial kernel.
  const Eigen::VectorXd g = core::linspace(0, 1, 5);
  const double rgb[3] = {200 / 255.0, 140 / 255.0, 30 / 255.0};
  Eigen::VectorXd r(3125);
  for (int k = 0; k < 25; ++k) {
    double ks = 0;
    for (int z = 0; z < 256; ++z)
      ks += std::exp(-3 * (std::pow((z % 16) / 16.0 - g[k % 5], 2) + std::pow((z / 16) / 16.0 - g[k / 5], 2))) / 256;
    for (int t = 0; t < 125; ++t)
      r[t + 125 * k] = ks * std::exp(-5 * (std::pow(rgb[0] - g[t % 5], 2) + std::pow(rgb[1] - g[(t / 5) % 5], 2) +
                                           std::pow(rgb[2] - g[t / 25], 2)));
  }
  EXPECT_LT(relMaxDiff(a.values.col(0).cast<double>(), c.projection().E * r), 1e-5);
}

// The normalised variant subtracts the local grey mean: adding the same offset to all
// three channels changes nothing (away from the zero padding of the box filters).
TEST(ColorKDES, NormalizedVariantIgnoresGreyOffsets) {
  ColorKDESParams p;
  p.variant = ColorVariant::NormalizedRGB;
  const ColorKDES c(p);
  const cv::Mat base = randomColor(48, 48, 9) / 2;
  const LocalDescriptors a = c.compute(base), b = c.compute(base + cv::Scalar(40, 40, 40));
  const LocalDescriptors plain_a = ColorKDES().compute(base), plain_b = ColorKDES().compute(base + cv::Scalar(40, 40, 40));
  const auto patches = core::denseGrid(48, 48);
  for (std::size_t i = 0; i < patches.size(); ++i)
    if (patches[i].x == 16 && patches[i].y == 16) {
      const auto k = static_cast<Eigen::Index>(i);
      EXPECT_LT((a.values.col(k) - b.values.col(k)).norm(), 1e-5 * a.values.col(k).norm());
      EXPECT_GT((plain_a.values.col(k) - plain_b.values.col(k)).norm(), 0.05 * plain_a.values.col(k).norm());
    }
}

TEST(GradientKDES, PaperWeightsRescalePatches) {
  GradientKDESParams p;
  p.weights = WeightNormalization::Paper;
  const GradientKDES paper(p), package;
  const cv::Mat d = randomDepth(40, 40, 3);
  const Eigen::MatrixXd A = package.rawKernelMaps(d), B = paper.rawKernelMaps(d);
  for (Eigen::Index i = 0; i < A.cols(); ++i) {
    const double ratio = B.col(i).norm() / A.col(i).norm();
    EXPECT_NEAR((B.col(i) - ratio * A.col(i)).norm(), 0.0, 1e-9 * B.col(i).norm());  // same direction
  }
}

// ---------------------------------------------------------------- inputs
TEST(ImageKDES, WrongTypesAreClearErrors) {
  const GradientKDES g;
  const LBPKDES l;
  const ColorKDES c;
  const cv::Mat f(32, 32, CV_32FC1, cv::Scalar(1));
  for (auto call : {std::function<void()>([&] { g.compute(f); }), std::function<void()>([&] { l.compute(f); })}) {
    try {
      call();
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("CV_16UC1"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("CV_8UC3"), std::string::npos) << e.what();
    }
  }
  try {
    c.compute(cv::Mat(32, 32, CV_16UC1, cv::Scalar(1)));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CV_8UC3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(g.compute(cv::Mat()), std::invalid_argument);
  const cv::Mat d = randomDepth(32, 32, 1);
  EXPECT_THROW(g.compute(d, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255))), std::invalid_argument);
  EXPECT_THROW(l.compute(d, cv::Mat(32, 32, CV_16UC1)), std::invalid_argument);
}

TEST(ImageKDES, CropsSmallerThanAPatchGiveEmptyResults) {
  const GradientKDES g;
  const LBPKDES l;
  for (const auto& out : {g.compute(randomDepth(15, 40, 1)), l.compute(randomDepth(40, 9, 1))}) {
    EXPECT_TRUE(out.empty());
    EXPECT_GT(out.image_width, 0);
    EXPECT_EQ(out.dim(), 200);
  }
  ColorKDESParams p;
  p.resize.enabled = false;
  const LocalDescriptors c = ColorKDES(p).compute(randomColor(12, 12, 1));
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(c.image_width, 12);
  // With the package's resize rule a 12 x 30 colour crop is enlarged (45 / 12) first.
  const LocalDescriptors r = g.compute(randomColor(12, 30, 1));
  EXPECT_EQ(r.image_width, 45);
  EXPECT_EQ(r.image_height, 113);
  EXPECT_FALSE(r.empty());
}

TEST(ImageKDES, ColourCropsAreResizedAndPositionsReferToTheResizedImage) {
  const GradientKDES g;
  const LocalDescriptors out = g.compute(randomColor(400, 200, 4));
  EXPECT_EQ(out.image_width, 300);
  EXPECT_EQ(out.image_height, 150);
  EXPECT_EQ(out.size(), static_cast<int>(core::denseGrid(300, 150).size()));
  EXPECT_LE(out.positions.row(0).maxCoeff(), 300.f);
  // Depth is never resized.
  EXPECT_EQ(g.compute(randomDepth(400, 200, 4)).image_width, 400);
}

TEST(ImageKDES, MaskSelectsPatchesWithEnoughObjectPixels) {
  const cv::Mat d = randomDepth(64, 48, 5);
  cv::Mat mask(48, 64, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 20, 48)).setTo(255);  // columns 0..19
  const GradientKDES g;
  const LocalDescriptors all = g.compute(d), some = g.compute(d, mask);
  // Patch at x0 = 0 has 16 x 16 inside, x0 = 8: 12 x 16 = 192 > 64, x0 = 16: 4 x 16 = 64 (not > 64).
  ASSERT_EQ(some.size(), 2 * 5);
  for (int i = 0; i < some.size(); ++i) {
    EXPECT_LE(some.positions(0, i), 8 + 7.5f);
    // The mask never changes values (only float rounding of differently sized products).
    EXPECT_LT((some.values.col(i) - all.values.col(i)).norm(), 1e-6 * all.values.col(i).norm());
  }
  EXPECT_EQ(g.compute(d, cv::Mat()).size(), all.size());
}

TEST(ImageKDES, ThreadSafeAndDeterministic) {
  const GradientKDES g;
  const LBPKDES l;
  const ColorKDES c;
  std::vector<cv::Mat> frames;
  for (unsigned i = 0; i < 4; ++i) frames.push_back(randomColor(70 + 5 * i, 60, i));
  std::vector<Eigen::MatrixXf> seq, par(frames.size() * 3);
  for (const auto& f : frames) {
    seq.push_back(g.compute(f).values);
    seq.push_back(l.compute(f).values);
    seq.push_back(c.compute(f).values);
  }
  std::vector<std::thread> th;
  for (std::size_t i = 0; i < frames.size(); ++i)
    th.emplace_back([&, i] {
      par[3 * i] = g.compute(frames[i]).values;
      par[3 * i + 1] = l.compute(frames[i]).values;
      par[3 * i + 2] = c.compute(frames[i]).values;
    });
  for (auto& t : th) t.join();
  for (std::size_t i = 0; i < seq.size(); ++i) EXPECT_EQ(seq[i], par[i]) << i;
}

// Real frames, including the ones with the most missing depth readings in a sample folder.
TEST(ImageKDES, RealFramesIncludingMissingDepth) {
  const auto dir = kdes::test::sharedData("rgbd-object-sample") / "ball" / "ball_3";
  KDES_REQUIRE_PATH(dir);
  std::vector<std::pair<double, std::string>> stems;
  int scanned = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::string suffix = "_depthcrop.png";
    if (name.size() < suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    if (++scanned > 60) break;
    const std::string stem = name.substr(0, name.size() - suffix.size());
    const frames::RGBDFrame f = frames::loadFrame(frames::FramePaths::forCrop(dir.string(), stem));
    stems.push_back({static_cast<double>(cv::countNonZero(f.depth == 0)) / f.depth.total(), stem});
  }
  ASSERT_FALSE(stems.empty());
  std::sort(stems.rbegin(), stems.rend());
  const GradientKDES g;
  const LBPKDES l;
  const ColorKDES c;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, stems.size()); ++i) {
    const frames::RGBDFrame f = frames::loadFrame(frames::FramePaths::forCrop(dir.string(), stems[i].second));
    SCOPED_TRACE(stems[i].second + " missing depth fraction " + std::to_string(stems[i].first));
    for (const LocalDescriptors& d : {g.compute(f.depth, f.mask), l.compute(f.depth), g.compute(f.color), l.compute(f.color),
                                      c.compute(f.color, f.mask)}) {
      EXPECT_TRUE(d.values.allFinite());
      EXPECT_EQ(d.dim(), 200);
    }
    EXPECT_EQ(g.compute(f.depth).size(), static_cast<int>(core::denseGrid(f.depth.cols, f.depth.rows).size()));
  }
}
