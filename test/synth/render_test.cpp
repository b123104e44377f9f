// Synthetic renderer: the maths of the ray caster and the sensor model, in memory.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "kdes/geometry/back_projection.h"
#include "kdes/synth/generator.h"
#include "kdes/synth/render.h"
#include "test_utils.h"

namespace {

using kdes::synth::CameraPose;
using kdes::synth::ObjectSpec;
using kdes::synth::RenderOptions;
using kdes::synth::renderFrame;
using kdes::synth::Shape;

ObjectSpec sphere(double r) {
  ObjectSpec s;
  s.category = "sphere";
  s.shape = Shape::Sphere;
  s.radius_m = r;
  s.texture = kdes::synth::Texture::Stripes;
  return s;
}

ObjectSpec catalogueObject(const std::string& category, int instance) {
  for (const auto& s : kdes::synth::defaultCatalogue(2011, 3))
    if (s.category == category && s.instance == instance) return s;
  throw std::runtime_error("no " + category);
}

// Object points (mask, valid depth) of a frame, camera frame, metres.
std::vector<Eigen::Vector3d> objectPoints(const kdes::frames::RGBDFrame& f, bool object = true) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  kdes::geometry::backProject(f, kdes::geometry::Intrinsics(), cloud);
  std::vector<Eigen::Vector3d> pts;
  for (int r = 0; r < f.height(); ++r)
    for (int c = 0; c < f.width(); ++c) {
      const auto& p = cloud.at(c, r);
      if (!std::isfinite(p.z) || ((f.mask.at<std::uint8_t>(r, c) != 0) != object)) continue;
      pts.emplace_back(p.x, p.y, p.z);
    }
  return pts;
}

// Least-squares sphere: |p|^2 = 2 c.p + k, r^2 = k + |c|^2.
void fitSphere(const std::vector<Eigen::Vector3d>& pts, Eigen::Vector3d& c, double& r) {
  Eigen::MatrixXd A(pts.size(), 4);
  Eigen::VectorXd b(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) << 2 * pts[i].transpose(), 1.0;
    b[static_cast<Eigen::Index>(i)] = pts[i].squaredNorm();
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  c = x.head<3>();
  r = std::sqrt(x[3] + c.squaredNorm());
}

}  // namespace

TEST(SynthRender, FrameHasTheDocumentedTypesAndLocation) {
  const auto f = renderFrame(sphere(0.05), CameraPose{0.9, 45, 0}, 1);
  EXPECT_EQ(f.color.type(), CV_8UC3);
  EXPECT_EQ(f.depth.type(), CV_16UC1);
  EXPECT_EQ(f.mask.type(), CV_8UC1);
  EXPECT_EQ(f.color.size(), f.depth.size());
  EXPECT_EQ(f.mask.size(), f.depth.size());
  EXPECT_TRUE(f.has_location);
  EXPECT_EQ(f.id.category, "sphere");
  double lo, hi;
  cv::minMaxLoc(f.mask, &lo, &hi);
  EXPECT_EQ(lo, 0);  // the crop includes some table around the object
  EXPECT_EQ(hi, 255);
  EXPECT_EQ(cv::countNonZero((f.mask != 0) & (f.mask != 255)), 0);
  EXPECT_GE(f.top_left.x, 0);
  EXPECT_GE(f.top_left.y, 0);
  EXPECT_LE(f.top_left.x + f.width(), 640);
  EXPECT_LE(f.top_left.y + f.height(), 480);
}

// The maths check of the ray caster and the crop/loc convention: back-projecting the
// ideal depth (only mm rounding) puts every sphere point at the radius from the centre
// given by worldToCamera, within 0.6 mm (rounding along the ray is <= 0.5 mm).
TEST(SynthRender, SpherePointsLieAtTheKnownRadiusAroundTheKnownCentre) {
  for (double d : {0.6, 0.9, 1.5, 2.4}) {
    const ObjectSpec s = sphere(0.05);
    const CameraPose pose{d, 40, 17};
    const auto f = renderFrame(s, pose, 5, RenderOptions::ideal());
    const Eigen::Vector3d centre = kdes::synth::worldToCamera(s, pose) * Eigen::Vector3d(0, 0, s.radius_m);
    EXPECT_NEAR(centre.z(), d, 1e-9);  // the camera looks at the object centre
    const auto pts = objectPoints(f);
    ASSERT_GT(pts.size(), 100u) << d;
    double max_err = 0;
    for (const auto& p : pts) max_err = std::max(max_err, std::abs((p - centre).norm() - s.radius_m));
    std::cout << "sphere at " << d << " m: max |dist - r| = " << max_err * 1e3 << " mm over " << pts.size()
              << " points\n";
    EXPECT_LT(max_err, 0.6e-3) << "distance " << d;

    // The same points with the crop placed one pixel off (a 0-/1-based loc mix-up) miss.
    kdes::frames::RGBDFrame shifted = f;
    shifted.top_left.x += 1;
    double max_shifted = 0;
    for (const auto& p : objectPoints(shifted))
      max_shifted = std::max(max_shifted, std::abs((p - centre).norm() - s.radius_m));
    EXPECT_GT(max_shifted, 0.6e-3) << "distance " << d;
  }
}

// With the Kinect-like model the fitted sphere is still within 1 mm of the truth.
TEST(SynthRender, NoisySphereFitsTheTrueSphere) {
  const ObjectSpec s = sphere(0.06);
  const CameraPose pose{0.9, 30, 0};
  const auto f = renderFrame(s, pose, 99);
  const Eigen::Vector3d centre = kdes::synth::worldToCamera(s, pose) * Eigen::Vector3d(0, 0, s.radius_m);
  Eigen::Vector3d c;
  double r;
  fitSphere(objectPoints(f), c, r);
  EXPECT_LT((c - centre).norm(), 1e-3);
  EXPECT_NEAR(r, s.radius_m, 1e-3);
}

// sigma(z) grows with z^2: the error at 2.4 m is about 4x the error at 1.2 m; its size
// at 1.2 m matches 1.43 mm * 1.2^2 with the disparity steps (~4.2 mm / sqrt(12)) added.
TEST(SynthRender, DepthNoiseGrowsWithDepthSquared) {
  const ObjectSpec s = sphere(0.07);
  double sd[2];
  int k = 0;
  for (double d : {1.2, 2.4}) {
    const CameraPose pose{d, 45, 0};
    RenderOptions noisy;
    noisy.drop_readings = false;
    const auto a = renderFrame(s, pose, 3, noisy), b = renderFrame(s, pose, 3, RenderOptions::ideal());
    ASSERT_EQ(a.top_left, b.top_left);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int r = 0; r < a.height(); ++r)
      for (int c = 0; c < a.width(); ++c) {
        const int za = a.depth.at<std::uint16_t>(r, c), zb = b.depth.at<std::uint16_t>(r, c);
        if (!za || !zb || !a.mask.at<std::uint8_t>(r, c)) continue;
        sum += za - zb, sum2 += double(za - zb) * (za - zb), ++n;
      }
    ASSERT_GT(n, 500);
    const double mean = sum / n;
    sd[k++] = std::sqrt(sum2 / n - mean * mean);
    EXPECT_LT(std::abs(mean), 0.3 * sd[k - 1] + 0.3) << d;  // unbiased
  }
  std::cout << "depth error sd: " << sd[0] << " mm at 1.2 m, " << sd[1] << " mm at 2.4 m (ratio " << sd[1] / sd[0]
            << ")\n";
  EXPECT_GT(sd[0], 1.8);
  EXPECT_LT(sd[0], 3.2);
  EXPECT_GT(sd[1] / sd[0], 3.3);
  EXPECT_LT(sd[1] / sd[0], 4.7);
}

TEST(SynthRender, MissingReadingsAtDepthEdgesNotInside) {
  const auto f = renderFrame(catalogueObject("cylinder", 2), CameraPose{0.9, 45, 0}, 11);
  const auto g = renderFrame(catalogueObject("cylinder", 2), CameraPose{0.9, 45, 0}, 11, RenderOptions::ideal());
  int edge = 0, edge_missing = 0, inner = 0, inner_missing = 0;
  for (int r = 3; r < f.height() - 3; ++r)
    for (int c = 3; c < f.width() - 3; ++c) {
      if (!f.mask.at<std::uint8_t>(r, c)) continue;
      bool boundary = false, deep = true;
      for (int dr = -3; dr <= 3; ++dr)
        for (int dc = -3; dc <= 3; ++dc) {
          const bool in = f.mask.at<std::uint8_t>(r + dr, c + dc) != 0;
          if (!in) deep = false;
          if (!in && std::abs(dr) + std::abs(dc) == 1) boundary = true;
        }
      const bool missing = f.depth.at<std::uint16_t>(r, c) == 0;
      EXPECT_NE(g.depth.at<std::uint16_t>(r, c), 0);  // the ideal sensor sees every object pixel
      if (boundary) edge++, edge_missing += missing;
      if (deep) inner++, inner_missing += missing;
    }
  ASSERT_GT(edge, 50);
  ASSERT_GT(inner, 500);
  const double fe = double(edge_missing) / edge, fi = double(inner_missing) / inner;
  std::cout << "missing readings: " << fe << " of edge pixels, " << fi << " of inner pixels\n";
  EXPECT_GT(fe, 0.15) << "edge pixels missing";
  EXPECT_LT(fi, 0.05) << "inner pixels missing";
  EXPECT_GT(fe, 5 * fi);
}

TEST(SynthRender, SameSeedSameFrameOtherSeedOtherNoise) {
  const ObjectSpec s = catalogueObject("mug", 1);
  const CameraPose pose{1.0, 45, 33};
  const auto a = renderFrame(s, pose, 7), b = renderFrame(s, pose, 7), c = renderFrame(s, pose, 8);
  EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0);
  EXPECT_EQ(cv::countNonZero(a.mask != b.mask), 0);
  // The seed drives only the sensor: same colour, mask and crop, different depth.
  EXPECT_EQ(a.top_left, c.top_left);
  EXPECT_EQ(cv::norm(a.color, c.color, cv::NORM_INF), 0);
  EXPECT_EQ(cv::countNonZero(a.mask != c.mask), 0);
  EXPECT_GT(cv::countNonZero(a.depth != c.depth), a.depth.total() / 10);
}

TEST(SynthRender, IdenticalForAnyThreadCount) {
  const ObjectSpec s = catalogueObject("torus", 2);
  const CameraPose pose{0.8, 60, 100};
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto a = renderFrame(s, pose, 5);
  omp_set_num_threads(3);
  const auto b = renderFrame(s, pose, 5);
  omp_set_num_threads(before);
  EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0);
}

// The scale-invariance use: the same object from 0.6 to 2.4 m; the image shrinks as 1/d.
TEST(SynthRender, ImageSizeScalesInverselyWithDistance) {
  const ObjectSpec s = catalogueObject("box", 1);
  const auto bbox = [&](double d) {
    const auto f = renderFrame(s, CameraPose{d, 45, 20}, 1, RenderOptions::ideal());
    return cv::boundingRect(f.mask);
  };
  const cv::Rect at06 = bbox(0.6), at12 = bbox(1.2), at24 = bbox(2.4);
  EXPECT_NEAR(double(at06.height) / at12.height, 2.0, 0.12);
  EXPECT_NEAR(double(at12.height) / at24.height, 2.0, 0.2);
}

// Every shape renders at every video elevation and turntable angle, and its depth lies
// within its bounding sphere around the look-at point.
TEST(SynthRender, EveryCatalogueShapeStaysInsideItsBoundingSphere) {
  for (const auto& s : kdes::synth::defaultCatalogue(2011, 3))
    for (double e : {30.0, 45.0, 60.0})
      for (double t : {0.0, 130.0}) {
        const CameraPose pose{1.0, e, t};
        const auto f = renderFrame(s, pose, 1, RenderOptions::ideal());
        const Eigen::Vector3d centre = kdes::synth::worldToCamera(s, pose) * Eigen::Vector3d(0, 0, 0.5 * s.objectHeight());
        const auto pts = objectPoints(f);
        ASSERT_GT(pts.size(), 200u) << s.instanceName();
        double max_r = 0;
        for (const auto& p : pts) max_r = std::max(max_r, (p - centre).norm());
        EXPECT_LE(max_r, s.boundingRadius() + 1e-3) << s.instanceName();
        EXPECT_GT(max_r, 0.6 * s.boundingRadius()) << s.instanceName();
      }
}

TEST(SynthRender, BadSpecOrPoseNamesTheField) {
  ObjectSpec s = sphere(-0.01);
  try {
    renderFrame(s, CameraPose{}, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius_m"), std::string::npos) << e.what();
  }
  try {
    renderFrame(sphere(0.05), CameraPose{0.04, 45, 0}, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("distance_m"), std::string::npos) << e.what();
  }
  try {
    renderFrame(sphere(0.05), CameraPose{1.0, 95, 0}, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elevation_deg"), std::string::npos) << e.what();
  }
  ObjectSpec t = catalogueObject("torus", 1);
  t.minor_radius_m = t.radius_m * 2;
  EXPECT_THROW(renderFrame(t, CameraPose{}, 1), std::invalid_argument);
}
