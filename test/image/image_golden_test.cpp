// Parity with the reference package (kdes_2.0 under Octave) on 12 real frames:
// ../shared/reference/golden (skipped when absent). Agreement reached (recorded in
// docs/kernel_descriptors.md) is printed by each test.
#include <gtest/gtest.h>

#include <iostream>

#include "golden_utils.h"
#include "kdes/image/gradient_kdes.h"
#include "kdes/image/lbp_kdes.h"

using namespace kdes;
using namespace kdes::image;
using kdes::test::goldenDir;

namespace {

struct Agreement {
  double worst_rel = 0;  // max over frames of max|ours - ref| / max|ref|
  std::string worst_frame;
};

// ||P_A - P_B||_F for the row spaces of A and B with orthonormal rows (both projections
// are): sqrt(2 m - 2 ||A B^T||_F^2), cheap even for 6400 columns.
double subspaceDistance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return std::sqrt(std::max(0.0, static_cast<double>(A.rows() + B.rows()) - 2.0 * (A * B.transpose()).squaredNorm()));
}

// Reference positions are 1-based top-left + 7.5; ours are 0-based centres.
void expectSameGrid(const LocalDescriptors& d, const kdes::test::GoldenDescriptor& g, const std::string& what) {
  ASSERT_EQ(d.size(), g.F.cols()) << what;
  ASSERT_EQ(d.image_width, g.width) << what;
  ASSERT_EQ(d.image_height, g.height) << what;
  for (int i = 0; i < d.size(); ++i) {
    ASSERT_EQ(static_cast<double>(d.positions(0, i)), g.x[i] - 1.0) << what << " patch " << i;
    ASSERT_EQ(static_cast<double>(d.positions(1, i)), g.y[i] - 1.0) << what << " patch " << i;
  }
}

const nlohmann::json& goldenFrames() {
  static const nlohmann::json j = kdes::test::readJson(goldenDir() / "index.json");
  return j["frames"];
}

Eigen::MatrixXd referenceE(const std::string& name, Eigen::Index rows, Eigen::Index cols) {
  return kdes::test::readColumnMajor<double>(goldenDir() / "params" / name, rows, cols);
}

template <typename Kdes>
Agreement compareAll(const Kdes& kdes, const std::string& suffix) {
  Agreement a;
  for (const auto& entry : goldenFrames()) {
    const std::string frame = entry["frame"];
    const frames::RGBDFrame f = kdes::test::loadGoldenFrame(entry);
    for (const std::string kind : {"depth", "rgb"}) {
      const auto g = kdes::test::readGolden(frame, kind + "_" + suffix);
      const LocalDescriptors d = kdes.compute(kind == "depth" ? f.depth : f.color, cv::Mat());
      expectSameGrid(d, g, frame + " " + kind);
      if (d.size() != g.F.cols()) continue;
      const double rel = (d.values.cast<double>() - g.F).cwiseAbs().maxCoeff() / g.F.cwiseAbs().maxCoeff();
      if (rel > a.worst_rel) a.worst_rel = rel, a.worst_frame = frame + " " + kind;
    }
  }
  return a;
}

}  // namespace

TEST(GoldenGradient, RawKernelMapsEqualReference) {
  KDES_REQUIRE_PATH(goldenDir() / "index.json");
  const frames::RGBDFrame f = kdes::test::loadGoldenFrame(goldenFrames()[0]);
  ASSERT_EQ(std::string(goldenFrames()[0]["frame"]), "apple_1_1_1");
  const GradientKDES g;
  for (const std::string kind : {"depth", "rgb"}) {
    const Eigen::MatrixXd ref = kdes::test::readColumnMajor<double>(
        goldenDir() / "apple_1_1_1" / (kind + "_gradkdes_rawmap_first5_2500x5_f64.bin"), 2500, 5);
    const Eigen::MatrixXd ours = g.rawKernelMaps(kind == "depth" ? f.depth : f.color).leftCols(5);
    const double rel = (ours - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
    std::cout << kind << " raw gradient maps: max |ours - ref| / max|ref| = " << rel << "\n";
    EXPECT_LT(rel, 1e-12) << kind;
  }
}

TEST(GoldenGradient, DescriptorsWithReferenceProjectionMatch) {
  KDES_REQUIRE_PATH(goldenDir() / "index.json");
  GradientKDES g;
  g.setProjection(referenceE("gradkdes_eigvectors_200x2500_f64.bin", 200, 2500));
  const Agreement a = compareAll(g, "gradkdes");
  std::cout << "gradient, reference E: worst max|diff|/max|F| = " << a.worst_rel << " (" << a.worst_frame << ")\n";
  EXPECT_LT(a.worst_rel, 1e-5);  // the golden README's bar for a float32 port
}

TEST(GoldenGradient, LearnedProjectionSpansTheReferenceSubspace) {
  KDES_REQUIRE_PATH(goldenDir() / "index.json");
  const nlohmann::json meta = kdes::test::readJson(goldenDir() / "params" / "gradkdes_eigvectors.json");
  const GradientKDES g;
  const core::KernelPCAProjection& P = g.projection();
  ASSERT_EQ(P.dim(), 200);
  double ev = 0;
  for (int i = 0; i < 200; ++i) ev = std::max(ev, std::abs(P.eigenvalues[i] - meta["eigvalues"][i].get<double>()));
  std::cout << "gradient eigenvalues: max |ours - ref| = " << ev << "\n";
  EXPECT_LT(ev, 1e-9 * P.eigenvalues[0]);
  // Cluster-aligned prefix: the rows before the last tie group touching the cut.
  const auto wide = core::learnKernelPCAKronecker(gradientBasisFactors(g.params()), 210);
  int m = 200;
  while (m > 0 && wide.eigenvalues[m - 1] - wide.eigenvalues[m] < 1e-9 * wide.eigenvalues[0]) --m;
  std::cout << "gradient: eigenvalue 200 = " << wide.eigenvalues[199] << ", 201 = " << wide.eigenvalues[200]
            << "; unambiguous prefix m = " << m << "\n";
  const Eigen::MatrixXd Eref = referenceE("gradkdes_eigvectors_200x2500_f64.bin", 200, 2500);
  const double proj = subspaceDistance(P.E.topRows(m), Eref.topRows(m));
  const double proj200 = subspaceDistance(P.E, Eref);
  std::cout << "gradient subspace: ||P_ours - P_ref||_F first " << m << " rows = " << proj << ", all 200 = " << proj200
            << "\n";
  EXPECT_LT(proj, 1e-6);
  EXPECT_LT(proj200, std::sqrt(2.0 * (200 - m)) + 1e-6);  // only the tie group at the cut may differ
  // Gram matrices of the patch descriptors of each frame, through the unambiguous prefix.
  double worst = 0;
  for (const auto& entry : goldenFrames()) {
    const frames::RGBDFrame f = kdes::test::loadGoldenFrame(entry);
    for (const std::string kind : {"depth", "rgb"}) {
      const auto ref = kdes::test::readGolden(entry["frame"], kind + "_gradkdes");
      const LocalDescriptors d = g.compute(kind == "depth" ? f.depth : f.color, cv::Mat());
      ASSERT_EQ(d.size(), ref.F.cols());
      const Eigen::MatrixXd Fo = d.values.cast<double>().topRows(m), Fr = ref.F.topRows(m);
      const double rel = (Fo.transpose() * Fo - Fr.transpose() * Fr).norm() / (Fr.transpose() * Fr).norm();
      worst = std::max(worst, rel);
    }
  }
  std::cout << "gradient, learned E: worst relative Frobenius error of patch Gram matrices (first " << m
            << " dims) = " << worst << "\n";
  EXPECT_LT(worst, 1e-5);
}

TEST(GoldenLBP, DescriptorsWithReferenceProjectionMatch) {
  KDES_REQUIRE_PATH(goldenDir() / "index.json");
  LBPKDES l;
  l.setProjection(referenceE("lbpkdes_eigvectors_200x6400_f64.bin", 200, 6400));
  const Agreement a = compareAll(l, "lbpkdes");
  std::cout << "LBP, reference E: worst max|diff|/max|F| = " << a.worst_rel << " (" << a.worst_frame << ")\n";
  EXPECT_LT(a.worst_rel, 1e-5);
}

TEST(GoldenLBP, LearnedProjectionAgreesOnCompleteEigenvalueClusters) {
  KDES_REQUIRE_PATH(goldenDir() / "index.json");
  const nlohmann::json meta = kdes::test::readJson(goldenDir() / "params" / "lbpkdes_eigvectors.json");
  const LBPKDES l;
  const core::KernelPCAProjection& P = l.projection();
  double ev = 0;
  for (int i = 0; i < 200; ++i) ev = std::max(ev, std::abs(P.eigenvalues[i] - meta["eigvalues"][i].get<double>()));
  std::cout << "LBP eigenvalues: max |ours - ref| = " << ev << "\n";
  // The reference's ARPACK run missed one vector of the 9.724 cluster (README): clusters
  // 13.11 x8, 11.87 x28, 10.74 x56 (92 rows) are complete in both.
  const int m = 92;
  EXPECT_LT(std::abs(P.eigenvalues[m - 1] - meta["eigvalues"][m - 1].get<double>()), 1e-9);
  const Eigen::MatrixXd Eref = referenceE("lbpkdes_eigvectors_200x6400_f64.bin", 200, 6400);
  const double proj = subspaceDistance(P.E.topRows(m), Eref.topRows(m));
  std::cout << "LBP subspace: ||P_ours - P_ref||_F first " << m << " rows = " << proj << "\n";
  EXPECT_LT(proj, 1e-6);
  double worst = 0;
  for (const auto& entry : goldenFrames()) {
    const frames::RGBDFrame f = kdes::test::loadGoldenFrame(entry);
    for (const std::string kind : {"depth", "rgb"}) {
      const auto ref = kdes::test::readGolden(entry["frame"], kind + "_lbpkdes");
      const LocalDescriptors d = l.compute(kind == "depth" ? f.depth : f.color, cv::Mat());
      ASSERT_EQ(d.size(), ref.F.cols());
      const Eigen::MatrixXd Fo = d.values.cast<double>().topRows(m), Fr = ref.F.topRows(m);
      worst = std::max(worst, (Fo.transpose() * Fo - Fr.transpose() * Fr).norm() / (Fr.transpose() * Fr).norm());
    }
  }
  std::cout << "LBP, learned E: worst relative Frobenius error of patch Gram matrices (first " << m
            << " dims) = " << worst << "\n";
  EXPECT_LT(worst, 1e-5);
}
