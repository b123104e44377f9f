// Chooses KPCAShape's gamma_k by validation on the shared sample, as recorded in
// docs/cloud_descriptors.md: instance recognition of apple_1, apple_3, apple_5, ball_1,
// every 5th frame, train videos 1 and 4, test video 2. Each frame's feature is the mean
// and standard deviation over its keypoints (at most 24 dense-grid keypoints, evenly
// spread) of the KPCAShape descriptor; the classifier is nearest centroid on
// standardised features (z-scores from the training set); eigenvalues below 1e-6 (the
// solver's tolerance) count as zero. Prints the test accuracy per
// gamma. Usage: features_kpca_gamma [gamma ...]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <vector>

#include <Eigen/Dense>
#include <pcl/common/io.h>

#include "kdes/features/kpca_shape.h"
#include "kdes/features/size_kdes.h"
#include "kdes/geometry/back_projection.h"
#include "kdes/frames/dataset.h"

int main(int argc, char** argv) {
  std::vector<double> gammas = {10, 30, 100, 300, 1000, 3000};
  if (argc > 1) {
    gammas.clear();
    for (int i = 1; i < argc; ++i) gammas.push_back(std::atof(argv[i]));
  }
  const std::filesystem::path root = std::filesystem::path(KDES_SHARED_DIR) / "data" / "rgbd-object-sample";
  if (!std::filesystem::exists(root)) {
    std::fprintf(stderr, "shared data not present: %s\n", root.c_str());
    return 0;
  }
  kdes::frames::DatasetFilter f;
  f.instances = {"apple_1", "apple_3", "apple_5", "ball_1"};
  f.subsample = 5;
  const auto ds = kdes::frames::Dataset::scan(root.string()).filtered(f);
  std::fprintf(stderr, "%zu frames\n", ds.size());
  struct Item {
    int label;
    bool test;
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;
    pcl::IndicesPtr keypoints;
  };
  std::vector<Item> items;
  std::map<std::string, int> labels;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto fr = ds.load(i);
    Item it;
    const std::string inst = fr.id.instanceName();
    if (!labels.count(inst)) labels[inst] = static_cast<int>(labels.size());
    it.label = labels[inst];
    it.test = fr.id.video == 2;
    pcl::PointCloud<pcl::PointXYZRGB> c;
    kdes::geometry::backProject(fr, kdes::geometry::Intrinsics(), c);
    it.cloud.reset(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::copyPointCloud(c, *it.cloud);
    kdes::SizeKDES<pcl::PointXYZ> grid;  // just for the default keypoints
    grid.setInputCloud(it.cloud);
    grid.setMaxPoints(1);
    pcl::PointCloud<kdes::SizeKDESSignature50> tmp;
    grid.compute(tmp);
    const auto& kp = grid.getKeypointIndices();
    it.keypoints.reset(new pcl::Indices);
    const std::size_t step = std::max<std::size_t>(1, (kp.size() + 23) / 24);
    for (std::size_t k = 0; k < kp.size(); k += step) it.keypoints->push_back(kp[k]);
    items.push_back(it);
  }
  for (double gamma : gammas) {
    Eigen::MatrixXd X(100, static_cast<Eigen::Index>(items.size()));
    for (std::size_t i = 0; i < items.size(); ++i) {
      kdes::KPCAShape<pcl::PointXYZ> k;
      k.setGamma(gamma);
      k.setNumberOfThreads(1);
      k.setInputCloud(items[i].cloud);
      k.setIndices(items[i].keypoints);
      pcl::PointCloud<kdes::KPCAShapeSignature50> out;
      k.compute(out);
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(50), sq = Eigen::VectorXd::Zero(50);
      int n = 0;
      for (const auto& s : out) {
        if (!std::isfinite(s.histogram[0])) continue;
        // Eigenvalues below 1e-6 are within the solver's tolerance (1e-7 per kernel entry):
        // zero them so standardisation cannot turn rounding into features.
        const Eigen::VectorXd v =
            Eigen::Map<const Eigen::VectorXf>(s.histogram, 50).cast<double>().unaryExpr([](double x) {
              return x < 1e-6 ? 0.0 : x;
            });
        mean += v, sq += v.cwiseProduct(v), ++n;
      }
      if (n) mean /= n, sq /= n;
      X.col(static_cast<Eigen::Index>(i)) << mean, (sq - mean.cwiseProduct(mean)).cwiseMax(0).cwiseSqrt();
    }
    // Standardise with the training set, then nearest centroid.
    std::vector<int> train;
    for (std::size_t i = 0; i < items.size(); ++i)
      if (!items[i].test) train.push_back(static_cast<int>(i));
    Eigen::VectorXd mu = Eigen::VectorXd::Zero(100), var = Eigen::VectorXd::Zero(100);
    for (int i : train) mu += X.col(i);
    mu /= train.size();
    for (int i : train) var += (X.col(i) - mu).cwiseAbs2();
    var = (var / train.size()).cwiseMax(1e-20);
    const Eigen::MatrixXd Z = (X.colwise() - mu).array().colwise() / var.cwiseSqrt().array();
    const int C = static_cast<int>(labels.size());
    Eigen::MatrixXd cent = Eigen::MatrixXd::Zero(100, C);
    Eigen::VectorXd cnt = Eigen::VectorXd::Zero(C);
    for (int i : train) cent.col(items[i].label) += Z.col(i), cnt[items[i].label] += 1;
    for (int c = 0; c < C; ++c) cent.col(c) /= std::max(1.0, cnt[c]);
    int correct = 0, total = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (!items[i].test) continue;
      Eigen::Index best;
      (cent.colwise() - Z.col(static_cast<Eigen::Index>(i))).colwise().squaredNorm().minCoeff(&best);
      correct += best == items[i].label;
      ++total;
    }
    std::printf("gamma %g: nearest-centroid test accuracy %.1f %% (%d / %d), train %zu frames\n", gamma,
                100.0 * correct / std::max(1, total), correct, total, train.size());
    std::fflush(stdout);
  }
  return 0;
}
