#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "kdes/geometry/back_projection.h"
#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::geometry::backProject;
using kdes::geometry::Intrinsics;

TEST(BackProjection, PinholeModelOnASyntheticCrop) {
  cv::Mat depth(4, 5, CV_16UC1, cv::Scalar(1000));
  depth.at<std::uint16_t>(1, 2) = 0;
  depth.at<std::uint16_t>(3, 4) = 2000;
  const cv::Point top_left(318, 238);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  backProject(depth, top_left, Intrinsics(), cloud);
  ASSERT_EQ(cloud.width, 5u);
  ASSERT_EQ(cloud.height, 4u);
  EXPECT_TRUE(cloud.isOrganized());
  EXPECT_FALSE(cloud.is_dense);
  EXPECT_TRUE(std::isnan(cloud.at(2, 1).x));
  // Pixel (row 2, col 2) is full-frame (320, 240): the principal point.
  EXPECT_FLOAT_EQ(cloud.at(2, 2).x, 0.f);
  EXPECT_FLOAT_EQ(cloud.at(2, 2).y, 0.f);
  EXPECT_FLOAT_EQ(cloud.at(2, 2).z, 1.f);
  // (row 3, col 4) = (322, 241) at 2 m: X = 2 * 2 / 570.3, Y = 1 * 2 / 570.3.
  EXPECT_NEAR(cloud.at(4, 3).x, 4.0 / 570.3, 1e-7);
  EXPECT_NEAR(cloud.at(4, 3).y, 2.0 / 570.3, 1e-7);
  EXPECT_FLOAT_EQ(cloud.at(4, 3).z, 2.f);
  const Eigen::Vector3f ext = kdes::geometry::cloudExtent(cloud);
  EXPECT_NEAR(ext.z(), 1.0, 1e-6);
}

TEST(BackProjection, MaskAndDepthRangeMakePointsInvalid) {
  cv::Mat depth(3, 3, CV_16UC1, cv::Scalar(1000));
  depth.at<std::uint16_t>(0, 0) = 15000;  // beyond max_depth_m
  cv::Mat mask(3, 3, CV_8UC1, cv::Scalar(255));
  mask.at<std::uint8_t>(1, 1) = 0;
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  kdes::geometry::BackProjectionOptions opt;
  backProject(depth, {0, 0}, Intrinsics(), cloud, cv::Mat(), mask, opt);
  EXPECT_TRUE(std::isnan(cloud.at(0, 0).z));
  EXPECT_FALSE(std::isnan(cloud.at(1, 1).z));  // mask ignored by default
  opt.apply_mask = true;
  backProject(depth, {0, 0}, Intrinsics(), cloud, cv::Mat(), mask, opt);
  EXPECT_TRUE(std::isnan(cloud.at(1, 1).z));
  EXPECT_FALSE(std::isnan(cloud.at(2, 2).z));
}

TEST(BackProjection, RejectsWrongTypes) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  EXPECT_THROW(backProject(cv::Mat(3, 3, CV_8UC1), {0, 0}, Intrinsics(), cloud), std::invalid_argument);
  EXPECT_THROW(backProject(cv::Mat(3, 3, CV_16UC1), {0, 0}, Intrinsics(), cloud, cv::Mat(4, 3, CV_8UC3)),
               std::invalid_argument);
}

namespace {

struct PcdPoint {
  float x, y, z;
  std::uint32_t rgb;
  int imX, imY;
};

// The dataset's ASCII PCD files: FIELDS x y z rgb imX imY (SOURCE.md of the PCD sample).
std::vector<PcdPoint> readDatasetPcd(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("DATA", 0) != 0) {
  }
  std::vector<PcdPoint> pts;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    PcdPoint p;
    float rgb, imx, imy;
    if (!(ls >> p.x >> p.y >> p.z >> rgb >> imx >> imy)) continue;
    std::memcpy(&p.rgb, &rgb, 4);
    p.imX = static_cast<int>(std::lround(imx));
    p.imY = static_cast<int>(std::lround(imy));
    pts.push_back(p);
  }
  return pts;
}

}  // namespace

TEST(BackProjection, AgreesWithTheDatasetsOwnPointClouds) {
  const fs::path pcds = kdes::test::sharedData("rgbd-object-pcd-sample");
  const fs::path crops = kdes::test::sharedData("rgbd-object-sample");
  KDES_REQUIRE_PATH(pcds);
  KDES_REQUIRE_PATH(crops);
  int files = 0;
  for (const char* stem : {"ball_1_1_1", "cap_1_1_1", "cell_phone_1_1_1", "cereal_box_1_1_1"}) {
    const auto id = *kdes::frames::parseFrameId(stem);
    const fs::path pcd = pcds / id.category / id.instanceName() / (std::string(stem) + ".pcd");
    if (!fs::exists(pcd)) continue;
    const auto frame = kdes::frames::loadFrame(
        kdes::frames::FramePaths::forCrop((crops / id.category / id.instanceName()).string(), stem));
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    backProject(frame, Intrinsics(), cloud);
    const auto pts = readDatasetPcd(pcd);
    ASSERT_GT(pts.size(), 900u);
    double max_err_m = 0;
    for (const PcdPoint& q : pts) {
      const int c = q.imX - frame.top_left.x, r = q.imY - frame.top_left.y;
      ASSERT_TRUE(c >= 0 && r >= 0 && c < frame.width() && r < frame.height()) << stem;
      const auto& p = cloud.at(c, r);
      ASSERT_TRUE(std::isfinite(p.z)) << stem << " pixel " << r << "," << c;
      // Dataset convention (x, y, z)_pcd = (X, Z, -Y) of our camera frame.
      max_err_m = std::max({max_err_m, std::abs(p.x - q.x) * 1.0, std::abs(p.z - q.y) * 1.0, std::abs(-p.y - q.z) * 1.0});
      EXPECT_EQ(q.rgb & 0xffffffu, (static_cast<std::uint32_t>(p.r) << 16) | (p.g << 8) | p.b) << stem;
    }
    // Stated agreement: within 0.05 mm (the files print about 6 significant digits).
    EXPECT_LT(max_err_m, 5e-5) << stem;
    std::cout << stem << ": " << pts.size() << " points, max error " << max_err_m * 1e3 << " mm\n";
    ++files;
  }
  EXPECT_EQ(files, 4);
}
