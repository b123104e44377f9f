// The C++ API's outputs for one frame, for tests/test_kdes.py to compare the Python
// module with: every local descriptor (image and point-cloud, package defaults) and the
// covariance descriptor, each as <out>/<name>.f32 (raw float32, row-major N x dim, the
// memory of the dim x N matrix) + <name>.shape ("N dim"), positions as <name>.pos.f32.
// Usage: kdes_python_reference <depthcrop.png> <out dir>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "kdes/features/covariance_descriptor.h"
#include "kdes/geometry/back_projection.h"
#include "kdes/image/color_kdes.h"
#include "kdes/image/gradient_kdes.h"
#include "kdes/image/lbp_kdes.h"
#include "kdes/pipeline/extractor.h"

namespace fs = std::filesystem;

namespace {

void write(const fs::path& out, const std::string& name, const float* data, long n, long dim) {
  std::ofstream(out / (name + ".f32"), std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n * dim * sizeof(float)));
  std::ofstream(out / (name + ".shape")) << n << " " << dim << "\n";
}

void write(const fs::path& out, const std::string& name, const kdes::LocalDescriptors& d) {
  write(out, name, d.values.data(), d.values.cols(), d.values.rows());
  std::ofstream(out / (name + ".pos.f32"), std::ios::binary)
      .write(reinterpret_cast<const char*>(d.positions.data()), static_cast<std::streamsize>(d.positions.size() * sizeof(float)));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: kdes_python_reference <depthcrop.png> <out dir>\n";
    return 1;
  }
  try {
    const fs::path in(argv[1]), out(argv[2]);
    fs::create_directories(out);
    std::string stem = in.filename().string();
    stem = stem.substr(0, stem.rfind("_depthcrop.png"));
    const kdes::frames::RGBDFrame f = kdes::frames::loadFrame(kdes::frames::FramePaths::forCrop(in.parent_path().string(), stem));
    write(out, "gradient", kdes::image::GradientKDES().compute(f.depth));
    write(out, "lbp", kdes::image::LBPKDES().compute(f.depth));
    write(out, "color", kdes::image::ColorKDES().compute(f.color));
    write(out, "rgb_gradient", kdes::image::GradientKDES().compute(f.color));
    const kdes::pipeline::PipelineConfig config;
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
    kdes::geometry::backProject(f, config.intrinsics, *cloud);
    using T = kdes::pipeline::DescriptorType;
    write(out, "size", kdes::pipeline::cloudDescriptors(T::Size, cloud, config));
    write(out, "kpca", kdes::pipeline::cloudDescriptors(T::KPCA, cloud, config));
    write(out, "spin", kdes::pipeline::cloudDescriptors(T::Spin, cloud, config));
    std::string why;
    const Eigen::VectorXf cov = kdes::computeCovarianceDescriptor(f, config.covariance.features, config.covariance.options, &why);
    if (!why.empty()) throw std::runtime_error(why);
    write(out, "covariance", cov.data(), 1, cov.size());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "kdes_python_reference: " << e.what() << "\n";
    return 2;
  }
}
