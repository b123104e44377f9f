// Parity of SizeKDES, SpinKDES and DepthNormalEstimation with the reference package's
// golden outputs (../shared/reference/golden, 12 real frames). The reference swaps the two
// numbers of _loc.txt (row offset used as the column offset); the golden clouds carry that
// swap, so these tests feed the swapped offset explicitly. The deterministic `_det`
// variants (all candidate points, no sampling) are compared value by value with the
// reference's projection matrices loaded, and through Gram matrices (rotation invariant)
// with kdes's own learned projections; the sampled variants statistically.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <Eigen/Dense>
#include <fstream>
#include <iostream>

#include "kdes/features/depth_normals.h"
#include "kdes/features/size_kdes.h"
#include "kdes/features/spin_kdes.h"
#include "kdes/geometry/back_projection.h"
#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

namespace {

namespace fs = std::filesystem;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

const std::vector<std::string> kFrames = {"apple_1_1_1",  "apple_1_2_1",      "apple_1_4_1",      "apple_3_1_50",
                                          "ball_1_1_1",   "ball_1_2_100",     "bowl_1_1_1",       "cap_1_1_1",
                                          "cell_phone_1_1_1", "cereal_box_1_1_1", "pliers_1_2_1", "soda_can_1_1_1"};

fs::path golden() { return kdes::test::sharedReference() / "golden"; }
fs::path goldenDepthOnly() { return kdes::test::sharedReference() / "golden-depthonly"; }

std::vector<char> readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(f), {});
}

Eigen::MatrixXd loadF64(const fs::path& p, int rows, int cols) {
  const auto b = readBytes(p);
  EXPECT_EQ(b.size(), sizeof(double) * rows * cols) << p;
  Eigen::MatrixXd M(rows, cols);
  std::memcpy(M.data(), b.data(), std::min(b.size(), sizeof(double) * rows * cols));  // column-major
  return M;
}

struct Golden {
  Eigen::MatrixXf F;  // dim x N
  std::vector<double> x, y;
};

Golden loadGolden(const std::string& frame, const std::string& name, int dim, const fs::path& root = golden()) {
  Golden g;
  std::ifstream js(root / frame / (name + ".json"));
  const auto j = nlohmann::json::parse(js);
  g.x = j["x"].get<std::vector<double>>();
  g.y = j["y"].get<std::vector<double>>();
  const int n = static_cast<int>(g.x.size());
  const auto b = readBytes(root / frame / (name + ".bin"));
  EXPECT_EQ(b.size(), sizeof(float) * dim * n);
  g.F.resize(dim, n);
  std::memcpy(g.F.data(), b.data(), std::min(b.size(), sizeof(float) * dim * n));
  return g;
}

// The frame's cloud exactly as the reference builds it: the offsets swapped.
Cloud::Ptr referenceCloud(const std::string& frame, const std::string& data = "rgbd-object-sample") {
  const std::string stem = frame;
  const std::string inst = frame.substr(0, frame.rfind('_', frame.rfind('_') - 1));
  const std::string cat = inst.substr(0, inst.rfind('_'));
  const fs::path dir = kdes::test::sharedData(data) / cat / inst;
  const auto f = kdes::frames::loadFrame(kdes::frames::FramePaths::forCrop(dir.string(), stem));
  // _loc.txt holds (x, y) 1-based; the reference uses y as the column offset and x as the row one.
  const cv::Point swapped(f.top_left.y + 1, f.top_left.x + 1);
  Cloud::Ptr c(new Cloud);
  kdes::geometry::backProject(f.depth, swapped, kdes::geometry::Intrinsics(), *c);
  return c;
}

template <typename Sig>
Eigen::MatrixXf asMatrix(const pcl::PointCloud<Sig>& out) {
  Eigen::MatrixXf M(Sig::descriptorSize(), out.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < Sig::descriptorSize(); ++k) M(k, static_cast<Eigen::Index>(i)) = out[i].histogram[k];
  return M;
}

double relFro(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  return (a.cast<double>() - b.cast<double>()).norm() / b.cast<double>().norm();
}
double relGram(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  const Eigen::MatrixXd A = a.cast<double>(), B = b.cast<double>();
  return (A.transpose() * A - B.transpose() * B).norm() / (B.transpose() * B).norm();
}

template <typename F>
void expectSamePositions(const F& f, const Golden& g, const std::string& frame) {
  const auto& px = f.getKeypointSurfaceIndices();
  ASSERT_EQ(px.size(), g.x.size()) << frame;
  const int W = f.getSurfaceWidth();
  for (std::size_t i = 0; i < px.size(); ++i) {
    EXPECT_EQ(px[i] % W + 1.5, g.x[i]) << frame << " keypoint " << i;
    EXPECT_EQ(px[i] / W + 1.5, g.y[i]) << frame << " keypoint " << i;
  }
}

class CloudParity : public ::testing::Test {
 protected:
  void SetUp() override { KDES_REQUIRE_PATH(golden() / "index.json"); KDES_REQUIRE_PATH(kdes::test::sharedData("rgbd-object-sample")); }
};

}  // namespace

TEST_F(CloudParity, SizeDetMatchesGoldenWithReferenceProjection) {
  auto Eref = std::make_shared<kdes::core::KernelPCAProjection>(
      kdes::core::projectionFromMatrix(loadF64(golden() / "params" / "sizekdes_eigvectors_50x100_f64.bin", 50, 100)));
  double worst = 0, worst_gram_own = 0, worst_rand = 0;
  for (const auto& frame : kFrames) {
    const auto cloud = referenceCloud(frame);
    const Golden g = loadGolden(frame, "pcloud_sizekdes_det", 50);
    kdes::SizeKDES<pcl::PointXYZRGB> f;
    f.setInputCloud(cloud);
    f.setMaxPoints(0);
    f.setProjection(Eref);
    pcl::PointCloud<kdes::SizeKDESSignature50> out;
    f.compute(out);
    expectSamePositions(f, g, frame);
    const Eigen::MatrixXf M = asMatrix(out);
    ASSERT_EQ(M.cols(), g.F.cols());
    const double err = (M - g.F).cwiseAbs().maxCoeff() / g.F.cwiseAbs().maxCoeff();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-5) << frame;
    // kdes's own learned projection: same descriptors up to a rotation of the output space.
    kdes::SizeKDES<pcl::PointXYZRGB> own;
    own.setInputCloud(cloud);
    own.setMaxPoints(0);
    own.compute(out);
    // Only the top 20 components are numerically determined (eigenvalues 21..50 of the
    // basis Gram are below 1e-12 of the largest; those rows are arbitrary in both).
    const double gram = relGram(asMatrix(out).topRows(20), g.F.topRows(20));
    worst_gram_own = std::max(worst_gram_own, gram);
    EXPECT_LT(gram, 1e-5) << frame;
    // Sampled (default) against the reference's sampled run: statistical agreement only.
    const Golden gr = loadGolden(frame, "pcloud_sizekdes", 50);
    f.setMaxPoints(1600);
    f.compute(out);
    const double rr = relFro(asMatrix(out), gr.F);
    worst_rand = std::max(worst_rand, rr);
    EXPECT_LT(rr, 0.05) << frame;
  }
  std::cout << "[ size parity ] det, reference E: max|F - golden| / max|golden| = " << worst
            << "; own E, relative Gram difference = " << worst_gram_own
            << "; sampled vs golden sampled, relative Frobenius = " << worst_rand << "\n";
}

TEST_F(CloudParity, SpinDetMatchesGoldenWithReferenceProjection) {
  auto Eref = std::make_shared<kdes::core::KernelPCAProjection>(kdes::core::projectionFromMatrix(
      loadF64(golden() / "params" / "normalkdes_eigvectors_200x2500_f64.bin", 200, 2500)));
  double worst = 0, worst_fro = 0, worst_gram_own = 0, worst_rand = 0;
  for (const auto& frame : kFrames) {
    const auto cloud = referenceCloud(frame);
    const Golden g = loadGolden(frame, "pcloud_normalkdes_det", 200);
    kdes::DepthNormalEstimation<pcl::PointXYZRGB> ne;
    ne.setInputCloud(cloud);
    ne.setDepthQuantum(0.001);  // the reference's double arithmetic on millimetre depth
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    ne.compute(*normals);
    kdes::SpinKDES<pcl::PointXYZRGB, pcl::Normal> f;
    f.setInputCloud(cloud);
    f.setInputNormals(normals);
    f.setMaxPoints(0);
    f.setProjection(Eref);
    pcl::PointCloud<kdes::SpinKDESSignature200> out;
    f.compute(out);
    expectSamePositions(f, g, frame);
    const Eigen::MatrixXf M = asMatrix(out);
    ASSERT_EQ(M.cols(), g.F.cols());
    const double err = (M - g.F).cwiseAbs().maxCoeff() / g.F.cwiseAbs().maxCoeff();
    const double fro = relFro(M, g.F);
    worst = std::max(worst, err);
    worst_fro = std::max(worst_fro, fro);
    EXPECT_LT(fro, 2e-5) << frame;
    EXPECT_LT(err, 1e-4) << frame;
    kdes::SpinKDES<pcl::PointXYZRGB, pcl::Normal> own;
    own.setInputCloud(cloud);
    own.setInputNormals(normals);
    own.setMaxPoints(0);
    own.compute(out);
    const double gram = relGram(asMatrix(out), g.F);
    worst_gram_own = std::max(worst_gram_own, gram);
    EXPECT_LT(gram, 2e-5) << frame;
    const Golden gr = loadGolden(frame, "pcloud_normalkdes", 200);
    f.setMaxPoints(256);
    f.compute(out);
    const double rr = relFro(asMatrix(out), gr.F);
    worst_rand = std::max(worst_rand, rr);
    EXPECT_LT(rr, 0.08) << frame;
  }
  std::cout << "[ spin parity ] det, reference E: max|F - golden| / max|golden| = " << worst
            << ", relative Frobenius = " << worst_fro << "; own E, relative Gram difference = " << worst_gram_own
            << "; sampled vs golden sampled, relative Frobenius = " << worst_rand << "\n";
}

TEST_F(CloudParity, LearnedProjectionsSpanTheReferenceSubspaces) {
  // Size: only ~18 eigenvalues are above rounding noise, so compare the top 12 rows.
  kdes::SizeKDES<pcl::PointXYZ> s;
  const Eigen::MatrixXd Es = s.projection()->E;
  const Eigen::MatrixXd Rs = loadF64(golden() / "params" / "sizekdes_eigvectors_50x100_f64.bin", 50, 100);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(std::fabs(Es.row(k).dot(Rs.row(k))), 1.0, 1e-6) << k;
  kdes::SpinKDES<pcl::PointXYZ, pcl::Normal> p;
  const Eigen::MatrixXd Ep = p.projection()->E;
  const Eigen::MatrixXd Rp = loadF64(golden() / "params" / "normalkdes_eigvectors_200x2500_f64.bin", 200, 2500);
  // Subspace of all 200 rows: projector difference.
  const double diff = (Ep.transpose() * Ep - Rp.transpose() * Rp).norm() / std::sqrt(200.0);
  std::cout << "[ spin projection ] || P_kdes - P_ref ||_F / sqrt(200) = " << diff << "\n";
  EXPECT_LT(diff, 1e-6);
}

// ---------------------------------------------------------------------------------------
// Depth-only frames (../shared/reference/golden-depthonly): masked _depthcrop.png (every
// background and border pixel 0), no colour and no _maskcrop.png. The reference keeps only
// grid points on the object, samples the size points among the object's points only, and
// returns no patch at all on some thin objects.

namespace {

const std::vector<std::string> kDepthOnlyFrames = {"apple_1_1_1", "cereal_box_5_1_1", "coffee_mug_1_1_6",
                                                   "toothbrush_1_1_1"};

class DepthOnlyParity : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(goldenDepthOnly() / "index.json")) << goldenDepthOnly() << " is missing";
    ASSERT_TRUE(fs::exists(kdes::test::sharedData("rgbd-object-depthonly-sample")))
        << kdes::test::sharedData("rgbd-object-depthonly-sample") << " is missing";
  }
  static Cloud::Ptr cloud(const std::string& frame) { return referenceCloud(frame, "rgbd-object-depthonly-sample"); }
};

}  // namespace

TEST_F(DepthOnlyParity, SizeMatchesGoldenOnMaskedCrops) {
  auto Eref = std::make_shared<kdes::core::KernelPCAProjection>(
      kdes::core::projectionFromMatrix(loadF64(golden() / "params" / "sizekdes_eigvectors_50x100_f64.bin", 50, 100)));
  double worst = 0, worst_gram_own = 0, worst_rand = 0;
  for (const auto& frame : kDepthOnlyFrames) {
    const auto c = cloud(frame);
    const Golden g = loadGolden(frame, "pcloud_sizekdes_det", 50, goldenDepthOnly());
    const Golden gr = loadGolden(frame, "pcloud_sizekdes", 50, goldenDepthOnly());
    ASSERT_EQ(g.x, gr.x) << frame;
    kdes::SizeKDES<pcl::PointXYZRGB> f;
    f.setInputCloud(c);
    f.setMaxPoints(0);
    f.setProjection(Eref);
    pcl::PointCloud<kdes::SizeKDESSignature50> out;
    f.compute(out);
    expectSamePositions(f, g, frame);
    EXPECT_TRUE(out.is_dense) << frame << ": every kept grid point is described";
    const Eigen::MatrixXf M = asMatrix(out);
    ASSERT_EQ(M.cols(), g.F.cols()) << frame;
    const double err = (M - g.F).cwiseAbs().maxCoeff() / g.F.cwiseAbs().maxCoeff();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-5) << frame;
    kdes::SizeKDES<pcl::PointXYZRGB> own;
    own.setInputCloud(c);
    own.setMaxPoints(0);
    own.compute(out);
    const double gram = relGram(asMatrix(out).topRows(20), g.F.topRows(20));
    worst_gram_own = std::max(worst_gram_own, gram);
    EXPECT_LT(gram, 1e-5) << frame;
    // Sampled (1600 of the object's points) against the reference's sampled run: the two
    // draws differ, each is within about 1 % of the all-points value.
    f.setMaxPoints(1600);
    f.compute(out);
    const double rr = relFro(asMatrix(out), gr.F);
    worst_rand = std::max(worst_rand, rr);
    EXPECT_LT(rr, 0.03) << frame;
    EXPECT_LT(relFro(asMatrix(out), g.F), 0.03) << frame;
  }
  std::cout << "[ size parity, depth-only ] det, reference E: max|F - golden| / max|golden| = " << worst
            << "; own E, relative Gram difference = " << worst_gram_own
            << "; sampled vs golden sampled, relative Frobenius = " << worst_rand << "\n";
}

TEST_F(DepthOnlyParity, SpinMatchesGoldenNormalOnMaskedCrops) {
  auto Eref = std::make_shared<kdes::core::KernelPCAProjection>(kdes::core::projectionFromMatrix(
      loadF64(golden() / "params" / "normalkdes_eigvectors_200x2500_f64.bin", 200, 2500)));
  double worst_fro = 0, worst_rand = 0;
  for (const auto& frame : kDepthOnlyFrames) {
    const auto c = cloud(frame);
    const Golden g = loadGolden(frame, "pcloud_normalkdes_det", 200, goldenDepthOnly());
    const Golden gr = loadGolden(frame, "pcloud_normalkdes", 200, goldenDepthOnly());
    kdes::DepthNormalEstimation<pcl::PointXYZRGB> ne;
    ne.setInputCloud(c);
    ne.setDepthQuantum(0.001);
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    ne.compute(*normals);
    kdes::SpinKDES<pcl::PointXYZRGB, pcl::Normal> f;
    f.setInputCloud(c);
    f.setInputNormals(normals);
    f.setMaxPoints(0);
    f.setProjection(Eref);
    pcl::PointCloud<kdes::SpinKDESSignature200> out;
    f.compute(out);
    // The normal rule drops no point the size rule keeps on these frames: same positions.
    expectSamePositions(f, g, frame);
    const Eigen::MatrixXf M = asMatrix(out);
    ASSERT_EQ(M.cols(), g.F.cols()) << frame;
    const double fro = relFro(M, g.F);
    worst_fro = std::max(worst_fro, fro);
    EXPECT_LT(fro, 2e-5) << frame;
    f.setMaxPoints(256);
    f.compute(out);
    const double rr = relFro(asMatrix(out), gr.F);
    worst_rand = std::max(worst_rand, rr);
    EXPECT_LT(rr, 0.05) << frame;
  }
  std::cout << "[ spin parity, depth-only ] det, reference E: relative Frobenius = " << worst_fro
            << "; sampled vs golden sampled = " << worst_rand << "\n";
}

TEST_F(DepthOnlyParity, ThinObjectsKeepNoPatchAsInTheReference) {
  // The 12 frames of the sample on which no grid point lands on the object (the
  // reference returns 50 x 0 / 200 x 0 without error); kdes gives no keypoint, no error.
  for (const std::string frame : {"dry_battery_3_1_1", "marker_9_1_1", "rubber_eraser_1_1_6", "toothbrush_5_1_6"}) {
    const auto c = cloud(frame);
    kdes::SizeKDES<pcl::PointXYZRGB> f;
    f.setInputCloud(c);
    pcl::PointCloud<kdes::SizeKDESSignature50> out;
    f.compute(out);
    EXPECT_EQ(out.size(), 0u) << frame;
  }
}
