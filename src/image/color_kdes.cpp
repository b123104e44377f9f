#include "kdes/image/color_kdes.h"

#include <cmath>
#include <ostream>
#include <stdexcept>

#include "kdes/core/basis.h"
#include "kdes/core/kernel_map.h"
#include "kdes/core/kernels.h"
#include "dense_image_descriptor_impl.h"
#include "pixel_arrays.h"
#include "projection_plan.h"

namespace kdes::image {

namespace {

constexpr const char* kWho = "ColorKDES";

void checkParams(const ColorKDESParams& p) {
  if (p.grid.patch_size < 1 || p.grid.step < 1) throw std::invalid_argument("ColorKDES: bad patch size or step");
  if (p.color_grid < 1 || p.spatial_grid < 1 || !(p.gamma_c > 0) || !(p.gamma_s > 0))
    throw std::invalid_argument("ColorKDES: bad basis parameters");
  if (p.nrgb_window < 1 || p.nrgb_window % 2 == 0) throw std::invalid_argument("ColorKDES: nrgb_window must be odd");
  if (!(p.contrast > 0) || !(p.nrgb_divisor > 0)) throw std::invalid_argument("ColorKDES: bad contrast/divisor");
}

// Colour channels in R, G, B order as column-major H x W arrays in [0, 1], plus weights.
struct ColorAttributes {
  Eigen::ArrayXXd ch[3];
  Eigen::ArrayXXd weight;  // per pixel (before per-patch normalisation)
};

ColorAttributes colorAttributes(const cv::Mat& bgr, const ColorKDESParams& p) {
  const int H = bgr.rows, W = bgr.cols;
  ColorAttributes a;
  for (auto& c : a.ch) c.resize(H, W);
  for (int y = 0; y < H; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) a.ch[c](y, x) = row[x][2 - c] / 255.0;
  }
  if (p.variant == ColorVariant::RGB) {
    a.weight = Eigen::ArrayXXd::Ones(H, W);
    return a;
  }
  const int n = p.nrgb_window;
  const Eigen::MatrixXd box = Eigen::MatrixXd::Constant(n, n, 1.0 / (n * n));
  const Eigen::ArrayXXd mu = detail::correlateZeroPad((a.ch[0] + a.ch[1] + a.ch[2]) / 3.0, box);
  Eigen::ArrayXXd sq = Eigen::ArrayXXd::Zero(H, W);
  for (auto& c : a.ch) {
    c -= mu;
    sq += c.square();
  }
  a.weight = (detail::correlateZeroPad(sq, box) + p.nrgb_epsilon).sqrt();
  for (auto& c : a.ch) c = c / a.weight / p.nrgb_divisor;
  return a;
}

template <typename Scalar>
std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>> colorFactors(const ColorAttributes& a,
                                                                                const ColorKDESParams& p) {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Row = Eigen::Array<Scalar, 1, Eigen::Dynamic>;
  const Eigen::VectorXd axis = core::linspace(0.0, 1.0, p.color_grid);
  const Scalar gamma = static_cast<Scalar>(p.gamma_c);
  std::vector<Mat> f;
  for (const auto& c : a.ch) {
    const Row v = Eigen::Map<const Eigen::ArrayXd>(c.data(), c.size()).transpose().cast<Scalar>();
    Mat k(p.color_grid, v.size());
    for (int j = 0; j < p.color_grid; ++j) k.row(j) = (-gamma * (v - static_cast<Scalar>(axis[j])).square()).exp().matrix();
    f.push_back(std::move(k));
  }
  return f;
}

// Fast path: a 256-entry table for 8-bit colour, the 2-exp recurrence otherwise.
std::vector<Eigen::MatrixXf> colorFactorsFast(const cv::Mat& bgr, const ColorAttributes& a, const ColorKDESParams& p) {
  const int n = p.color_grid;
  const double step = n > 1 ? 1.0 / (n - 1) : 0.0;
  std::vector<Eigen::MatrixXf> f(3);
  if (p.variant == ColorVariant::RGB) {
    Eigen::MatrixXf table(n, 256);
    for (int v = 0; v < 256; ++v)
      for (int k = 0; k < n; ++k) table(k, v) = static_cast<float>(std::exp(-p.gamma_c * std::pow(v / 255.0 - k * step, 2)));
    const int H = bgr.rows, W = bgr.cols;
    for (auto& m : f) m.resize(n, static_cast<Eigen::Index>(W) * H);
    for (int x = 0; x < W; ++x)
      for (int y = 0; y < H; ++y) {
        const cv::Vec3b px = bgr.at<cv::Vec3b>(y, x);
        const Eigen::Index z = y + static_cast<Eigen::Index>(H) * x;
        for (int c = 0; c < 3; ++c) f[c].col(z) = table.col(px[2 - c]);
      }
    return f;
  }
  for (int c = 0; c < 3; ++c)
    detail::gridKernel(Eigen::Map<const Eigen::ArrayXd>(a.ch[c].data(), a.ch[c].size()).cast<float>(), 0.0, step, n,
                       p.gamma_c, f[c]);
  return f;
}

Eigen::VectorXd patchScales(const ColorAttributes& a, const std::vector<core::GridPatch>& patches,
                            const ColorKDESParams& p) {
  const Eigen::Index n = static_cast<Eigen::Index>(patches.size());
  if (p.variant == ColorVariant::RGB)
    return Eigen::VectorXd::Constant(n, 1.0 / (static_cast<double>(p.grid.patch_size) * p.grid.patch_size));
  return detail::contrastScalesOf(a.weight, patches, p);
}

}  // namespace

std::vector<Eigen::MatrixXd> colorBasisFactors(const ColorKDESParams& p) {
  checkParams(p);
  const Eigen::MatrixXd c = core::linspace(0.0, 1.0, p.color_grid).transpose();
  const Eigen::MatrixXd Kc = core::gaussianKernel(c, c, p.gamma_c);
  const Eigen::MatrixXd Ks = detail::spatialGram(p.spatial_grid, p.gamma_s);
  return {Kc, Kc, Kc, Ks, Ks};
}

template <>
struct detail::DescriptorTraits<ColorKDESParams> {
  using Plan = FactorPlan;
  static constexpr const char* kName = kWho;

  static void writeKey(std::ostream& key, const ColorKDESParams& p) {
    key << "color:c" << p.color_grid << ":gc" << p.gamma_c << ":s" << p.spatial_grid << ":gs"
        << p.gamma_s;
  }

  static void check(const ColorKDESParams& p) { checkParams(p); }

  static std::vector<Eigen::MatrixXd> basisFactors(const ColorKDESParams& p) { return colorBasisFactors(p); }

  static int basisSize(const ColorKDESParams& p) {
    return p.color_grid * p.color_grid * p.color_grid * p.spatial_grid * p.spatial_grid;
  }

  static Plan plan(const core::KernelPCAProjection& projection, const ColorKDESParams& p) {
    const Eigen::MatrixXd Ks = detail::spatialFactorOf(p);
    const int n = p.color_grid;
    return detail::makeFactorPlan(projection, {n, n, n}, Ks, Ks);
  }

  static ConvertedImage convert(const ColorKDESParams& p, const cv::Mat& image, const cv::Mat& mask) {
    return convertColour(image, mask, p.resize, kWho);
  }

  static void describe(const ColorKDESParams& p, const Plan& plan, const cv::Mat& pixels,
                       const std::vector<core::GridPatch>& patches, Eigen::MatrixXf& values) {
    const ColorAttributes a = colorAttributes(pixels, p);
    const std::vector<Eigen::MatrixXf> raw = colorFactorsFast(pixels, a, p);
    const Eigen::VectorXf w = Eigen::Map<const Eigen::VectorXd>(a.weight.data(), a.weight.size()).cast<float>();
    Eigen::MatrixXf maps;
    detail::tiledKernelMaps(plan, detail::transformFactors(plan, raw, w), pixels.cols, pixels.rows, patches,
                            p.grid.patch_size, maps);
    values = detail::projectMaps(plan, maps);
    values *= patchScales(a, patches, p).cast<float>().asDiagonal();
  }

  static Eigen::MatrixXd kernelMaps(const ColorKDESParams& p, const cv::Mat& pixels, const std::vector<core::GridPatch>& patches) {
    const ColorAttributes a = colorAttributes(pixels, p);
    const std::vector<Eigen::MatrixXd> f = colorFactors<double>(a, p);
    const Eigen::Index P = a.weight.size(), n = p.color_grid;
    Eigen::MatrixXd A(n * n * n, P);
    for (Eigen::Index z = 0; z < P; ++z)
      for (Eigen::Index ib = 0; ib < n; ++ib)
        for (Eigen::Index ig = 0; ig < n; ++ig)
          A.col(z).segment(n * (ig + n * ib), n) = a.weight.data()[z] * f[2](ib, z) * f[1](ig, z) * f[0].col(z);
    const Eigen::MatrixXd Ks = detail::spatialFactorOf(p);
    Eigen::MatrixXd maps;
    core::patchKernelMaps<double>(A, pixels.cols, pixels.rows, patches, p.grid.patch_size, Ks, Ks, maps);
    maps *= patchScales(a, patches, p).asDiagonal();
    return maps;
  }

  static double multiplyAdds(const ColorKDESParams& p, const Plan& plan, int width, int height,
                             const std::vector<core::GridPatch>& grid_patches) {
    const double P = static_cast<double>(width) * height;
    const double n = p.color_grid;
    double madds = P * (3 * n * n + 2.0 * plan.attributeRows());
    if (p.variant == ColorVariant::NormalizedRGB) madds += P * 2 * p.nrgb_window * p.nrgb_window;
    return madds + detail::tiledMapMadds(plan, grid_patches, height, p.grid.patch_size, p.grid.step);
  }
};

template class DenseImageDescriptor<ColorKDESParams>;

}  // namespace kdes::image
