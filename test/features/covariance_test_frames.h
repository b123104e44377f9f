#pragma once
// Synthetic crops for the covariance tests, ray cast here (independent of kdes::synth):
// a fronto-parallel plane and a textured sphere, in a crop centred on the principal
// point (odd size, so a 180-degree image rotation is a rotation of the cloud about Z).
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>

#include "kdes/geometry/intrinsics.h"
#include "kdes/frames/rgbd_frame.h"

namespace kdes::test {

inline cv::Point centredTopLeft(int size, const geometry::Intrinsics& K = geometry::Intrinsics()) {
  return {static_cast<int>(K.cx) - (size - 1) / 2, static_cast<int>(K.cy) - (size - 1) / 2};
}

/// Fronto-parallel plane at depth_mm, uniform colour, mask = a centred square of side `side`.
inline frames::RGBDFrame flatFrame(int size, int side, int depth_mm, cv::Vec3b bgr) {
  frames::RGBDFrame f;
  f.depth = cv::Mat(size, size, CV_16UC1, cv::Scalar(depth_mm));
  f.color = cv::Mat(size, size, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2]));
  f.mask = cv::Mat::zeros(size, size, CV_8UC1);
  const int o = (size - side) / 2;
  f.mask(cv::Rect(o, o, side, side)).setTo(255);
  f.top_left = centredTopLeft(size);
  f.has_location = true;
  return f;
}

/// Sphere of radius R (m) centred at c (camera frame, m) in a size x size centred crop;
/// depth rounded to mm; colour a smooth pattern of the 3D surface point (textured, so
/// image features vary); mask = sphere pixels; background depth 0 (no table).
inline frames::RGBDFrame sphereFrame(int size, double R, const cv::Vec3d& c, bool textured = true,
                                 const geometry::Intrinsics& K = geometry::Intrinsics()) {
  frames::RGBDFrame f;
  f.depth = cv::Mat::zeros(size, size, CV_16UC1);
  f.color = cv::Mat(size, size, CV_8UC3, cv::Scalar(40, 40, 40));
  f.mask = cv::Mat::zeros(size, size, CV_8UC1);
  f.top_left = centredTopLeft(size, K);
  f.has_location = true;
  for (int r = 0; r < size; ++r)
    for (int col = 0; col < size; ++col) {
      const double u = col + f.top_left.x, v = r + f.top_left.y;
      const cv::Vec3d d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const double dd = d.dot(d), dc = d.dot(c), cc = c.dot(c) - R * R;
      const double disc = dc * dc - dd * cc;
      if (disc < 0) continue;
      const double t = (dc - std::sqrt(disc)) / dd;  // z = t since d_z = 1
      const cv::Vec3d p = t * d;
      f.depth.at<std::uint16_t>(r, col) = static_cast<std::uint16_t>(std::lround(t * 1000.0));
      f.mask.at<std::uint8_t>(r, col) = 255;
      double a = 0.5, b = 0.5, g = 0.5;
      if (textured) {
        a = 0.5 + 0.4 * std::sin(60.0 * p[0] + 20.0 * p[1]);
        b = 0.5 + 0.4 * std::cos(45.0 * p[1] - 15.0 * p[0] + 0.3);
        g = 0.5 + 0.3 * std::sin(30.0 * (p[0] + p[1]) + 1.0);
      }
      f.color.at<cv::Vec3b>(r, col) =
          cv::Vec3b(static_cast<std::uint8_t>(255 * b), static_cast<std::uint8_t>(255 * g),
                    static_cast<std::uint8_t>(255 * a));
    }
  return f;
}

}  // namespace kdes::test
