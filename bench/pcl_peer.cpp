// bench_pcl_peer: what a PCL user runs today instead of kdes_extract, the baseline of the
// whole-process benchmark (bench/whole_process.py). Written only with OpenCV and PCL, as
// such a user would (it does not link libkdes): for every frame of a list, decode the
// depth and mask crops (cv::imread), back-project the masked depth into a cloud (the
// dataset's intrinsics: f = 570.3 px, centre (320, 240), crop offset from _loc.txt),
// estimate normals (pcl::NormalEstimationOMP, radius 1 cm, one thread), and compute two
// global descriptors (pcl::VFHEstimation, pcl::ESFEstimation); then write all descriptors
// to one binary file (frames x (308 + 640) float32).
//
// Usage: bench_pcl_peer LIST OUTPUT, LIST holding one frame per line:
//   <depthcrop.png> <maskcrop.png> <loc.txt>
// Prints the frame loop's time per frame on stderr.
#include <pcl/features/esf.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/vfh.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct FrameFiles {
  std::string depth, mask, loc;
};

pcl::PointCloud<pcl::PointXYZ>::Ptr maskedCloud(const FrameFiles& f) {
  const cv::Mat depth = cv::imread(f.depth, cv::IMREAD_UNCHANGED);
  const cv::Mat mask = cv::imread(f.mask, cv::IMREAD_UNCHANGED);
  if (depth.empty() || depth.type() != CV_16UC1) throw std::runtime_error(f.depth + ": not a 16-bit depth PNG");
  int x0 = 1, y0 = 1;
  std::ifstream loc(f.loc);
  char comma = 0;
  loc >> x0 >> comma >> y0;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  const float fx = 570.3f, cx = 320.f, cy = 240.f;
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) {
      const unsigned short d = depth.at<unsigned short>(r, c);
      if (d == 0 || (!mask.empty() && mask.at<unsigned char>(r, c) == 0)) continue;
      const float z = d / 1000.f;
      const float u = static_cast<float>(c + x0 - 1), v = static_cast<float>(r + y0 - 1);
      cloud->push_back(pcl::PointXYZ((u - cx) * z / fx, (v - cy) * z / fx, z));
    }
  return cloud;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: bench_pcl_peer LIST OUTPUT\n";
    return 2;
  }
  std::vector<FrameFiles> frames;
  std::ifstream list(argv[1]);
  for (std::string line; std::getline(list, line);) {
    std::istringstream in(line);
    FrameFiles f;
    if (in >> f.depth >> f.mask >> f.loc) frames.push_back(f);
  }
  if (frames.empty()) {
    std::cerr << argv[1] << ": no frames listed\n";
    return 2;
  }
  std::vector<float> out;
  const auto start = std::chrono::steady_clock::now();
  for (const FrameFiles& f : frames) {
    const auto cloud = maskedCloud(f);
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(1);
    ne.setInputCloud(cloud);
    ne.setSearchMethod(tree);
    ne.setRadiusSearch(0.01);
    auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    ne.compute(*normals);

    pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
    vfh.setInputCloud(cloud);
    vfh.setInputNormals(normals);
    vfh.setSearchMethod(tree);
    pcl::PointCloud<pcl::VFHSignature308> v;
    vfh.compute(v);

    pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> esf;
    esf.setInputCloud(cloud);
    pcl::PointCloud<pcl::ESFSignature640> e;
    esf.compute(e);

    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int i = 0; i < 308; ++i) out.push_back(v.empty() ? nan : v[0].histogram[i]);
    for (int i = 0; i < 640; ++i) out.push_back(e.empty() ? nan : e[0].histogram[i]);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ofstream bin(argv[2], std::ios::binary);
  bin.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size() * sizeof(float)));
  if (!bin) {
    std::cerr << argv[2] << ": cannot write\n";
    return 1;
  }
  std::fprintf(stderr, "pcl_peer: %zu frames, loop %.1f ms per frame\n", frames.size(), 1000.0 * seconds / frames.size());
  return 0;
}
