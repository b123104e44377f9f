#include "kdes/image/gradient_kdes.h"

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

constexpr const char* kWho = "GradientKDES";

void checkParams(const GradientKDESParams& p) {
  if (p.grid.patch_size < 2 || p.grid.step < 1) throw std::invalid_argument("GradientKDES: bad patch size or step");
  if (!(p.sigma_edge > 0)) throw std::invalid_argument("GradientKDES: sigma_edge must be positive");
  if (p.orientation_grid < 1 || p.circle_points < 1 || p.spatial_grid < 1)
    throw std::invalid_argument("GradientKDES: basis sizes must be positive");
  if (!(p.gamma_o > 0) || !(p.gamma_s > 0)) throw std::invalid_argument("GradientKDES: gammas must be positive");
  if (!(p.contrast > 0) || !(p.paper_epsilon >= 0)) throw std::invalid_argument("GradientKDES: bad contrast/epsilon");
}

Eigen::MatrixXd circlePoints(int n) {
  Eigen::MatrixXd c(2, n);
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * M_PI * k / n;
    c(0, k) = std::cos(t), c(1, k) = std::sin(t);
  }
  return c;
}

std::vector<int> attributeSizes(const GradientKDESParams& p) {
  if (p.orientation_basis == OrientationBasis::Grid) return {p.orientation_grid, p.orientation_grid};
  return {p.circle_points};
}

// 5 x 5 (for sigma 0.8) Gaussian-derivative filters of the package (gen_dgauss): the
// discrete gradient (MATLAB `gradient`: central differences inside, one-sided at the
// ends) of a normalised Gaussian, each scaled so that sum |G| = 2.
void derivativeFilters(double sigma, Eigen::MatrixXd& GX, Eigen::MatrixXd& GY) {
  const int half = 2 * static_cast<int>(std::ceil(sigma));
  const int n = 2 * half + 1;
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double y = i - half, x = j - half;
      G(i, j) = std::exp(-(x * x + y * y) / (2 * sigma * sigma));
    }
  G /= G.sum();
  GX.resize(n, n), GY.resize(n, n);
  for (int k = 0; k < n; ++k) {
    const int lo = std::max(k - 1, 0), hi = std::min(k + 1, n - 1);
    GX.col(k) = (G.col(hi) - G.col(lo)) / (hi - lo);
    GY.row(k) = (G.row(hi) - G.row(lo)) / (hi - lo);
  }
  GX *= 2.0 / GX.cwiseAbs().sum();
  GY *= 2.0 / GY.cwiseAbs().sum();
}

struct Gradients {
  Eigen::ArrayXXd mag;  // H x W, floored
  Eigen::ArrayXXd ox, oy;
};

Gradients gradients(const Eigen::ArrayXXd& I, const GradientKDESParams& p) {
  Eigen::MatrixXd GX, GY;
  derivativeFilters(p.sigma_edge, GX, GY);
  const Eigen::ArrayXXd gx = detail::correlateZeroPad(I, GX);
  const Eigen::ArrayXXd gy = detail::correlateZeroPad(I, GY);
  Gradients g;
  g.mag = (gx.square() + gy.square()).sqrt().max(p.magnitude_floor);
  g.ox = gx / g.mag;
  g.oy = gy / g.mag;
  return g;
}

// Raw kernel vectors of each attribute factor, n_d x P (pixels in column-major order).
// Float (the fast path): the evenly spaced grid by the 2-exp recurrence.
std::vector<Eigen::MatrixXf> orientationFactorsFast(const Gradients& g, const GradientKDESParams& p);

template <typename Scalar>
std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>> orientationFactors(const Gradients& g,
                                                                                       const GradientKDESParams& p) {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Row = Eigen::Array<Scalar, 1, Eigen::Dynamic>;
  const Eigen::Index P = g.mag.size();
  const Row ox = Eigen::Map<const Eigen::ArrayXd>(g.ox.data(), P).transpose().cast<Scalar>();
  const Row oy = Eigen::Map<const Eigen::ArrayXd>(g.oy.data(), P).transpose().cast<Scalar>();
  const Scalar gamma = static_cast<Scalar>(p.gamma_o);
  std::vector<Mat> f;
  if (p.orientation_basis == OrientationBasis::Grid) {
    const Eigen::VectorXd axis = core::linspace(-1.0, 1.0, p.orientation_grid);
    Mat kx(p.orientation_grid, P), ky(p.orientation_grid, P);
    for (int k = 0; k < p.orientation_grid; ++k) {
      const Scalar b = static_cast<Scalar>(axis[k]);
      kx.row(k) = (-gamma * (ox - b).square()).exp().matrix();
      ky.row(k) = (-gamma * (oy - b).square()).exp().matrix();
    }
    f.push_back(std::move(kx));
    f.push_back(std::move(ky));
  } else {
    const Eigen::MatrixXd c = circlePoints(p.circle_points);
    Mat kc(p.circle_points, P);
    for (int k = 0; k < p.circle_points; ++k) {
      const Scalar cx = static_cast<Scalar>(c(0, k)), cy = static_cast<Scalar>(c(1, k));
      kc.row(k) = (-gamma * ((ox - cx).square() + (oy - cy).square())).exp().matrix();
    }
    f.push_back(std::move(kc));
  }
  return f;
}

std::vector<Eigen::MatrixXf> orientationFactorsFast(const Gradients& g, const GradientKDESParams& p) {
  if (p.orientation_basis != OrientationBasis::Grid) return orientationFactors<float>(g, p);
  const Eigen::Index P = g.mag.size();
  const double step = p.orientation_grid > 1 ? 2.0 / (p.orientation_grid - 1) : 0.0;
  std::vector<Eigen::MatrixXf> f(2);
  detail::gridKernel(Eigen::Map<const Eigen::ArrayXd>(g.ox.data(), P).cast<float>(), -1.0, step, p.orientation_grid,
                     p.gamma_o, f[0]);
  detail::gridKernel(Eigen::Map<const Eigen::ArrayXd>(g.oy.data(), P).cast<float>(), -1.0, step, p.orientation_grid,
                     p.gamma_o, f[1]);
  return f;
}

}  // namespace

std::vector<Eigen::MatrixXd> gradientBasisFactors(const GradientKDESParams& p) {
  checkParams(p);
  std::vector<Eigen::MatrixXd> f;
  if (p.orientation_basis == OrientationBasis::Grid) {
    const Eigen::MatrixXd axis = core::linspace(-1.0, 1.0, p.orientation_grid).transpose();
    const Eigen::MatrixXd K = core::gaussianKernel(axis, axis, p.gamma_o);
    f.push_back(K);
    f.push_back(K);
  } else {
    const Eigen::MatrixXd c = circlePoints(p.circle_points);
    f.push_back(core::gaussianKernel(c, c, p.gamma_o));
  }
  const Eigen::MatrixXd Ks = detail::spatialGram(p.spatial_grid, p.gamma_s);
  f.push_back(Ks);
  f.push_back(Ks);
  return f;
}

template <>
struct detail::DescriptorTraits<GradientKDESParams> {
  using Plan = FactorPlan;
  static constexpr const char* kName = kWho;

  static void writeKey(std::ostream& key, const GradientKDESParams& p) {
    key << "gradient:" << (p.orientation_basis == OrientationBasis::Grid ? "grid" : "circle") << ":"
        << p.orientation_grid << ":" << p.circle_points << ":go" << p.gamma_o << ":s"
        << p.spatial_grid << ":gs" << p.gamma_s;
  }

  static void check(const GradientKDESParams& p) { checkParams(p); }

  static std::vector<Eigen::MatrixXd> basisFactors(const GradientKDESParams& p) { return gradientBasisFactors(p); }

  static int basisSize(const GradientKDESParams& p) {
    int n = 1;
    for (int s : attributeSizes(p)) n *= s;
    return n * p.spatial_grid * p.spatial_grid;
  }

  static Plan plan(const core::KernelPCAProjection& projection, const GradientKDESParams& p) {
    const Eigen::MatrixXd Ks = detail::spatialFactorOf(p);
    return detail::makeFactorPlan(projection, attributeSizes(p), Ks, Ks);
  }

  static ConvertedImage convert(const GradientKDESParams& p, const cv::Mat& image, const cv::Mat& mask) {
    return convertToScalar(image, mask, p.resize, kWho);
  }

  static void describe(const GradientKDESParams& p, const Plan& plan, const cv::Mat& pixels,
                       const std::vector<core::GridPatch>& patches, Eigen::MatrixXf& values) {
    const Gradients g = gradients(detail::toEigen(pixels), p);
    const std::vector<Eigen::MatrixXf> raw = orientationFactorsFast(g, p);
    const Eigen::VectorXf m = Eigen::Map<const Eigen::VectorXd>(g.mag.data(), g.mag.size()).cast<float>();
    Eigen::MatrixXf maps;
    detail::tiledKernelMaps(plan, detail::transformFactors(plan, raw, m), pixels.cols, pixels.rows, patches,
                            p.grid.patch_size, maps);
    values = detail::projectMaps(plan, maps);
    values *= detail::contrastScalesOf(g.mag, patches, p).cast<float>().asDiagonal();
  }

  static Eigen::MatrixXd kernelMaps(const GradientKDESParams& p, const cv::Mat& pixels, const std::vector<core::GridPatch>& patches) {
    const Gradients g = gradients(detail::toEigen(pixels), p);
    const std::vector<Eigen::MatrixXd> f = orientationFactors<double>(g, p);
    const Eigen::Index P = g.mag.size();
    Eigen::MatrixXd A;
    if (f.size() == 2) {
      const Eigen::Index n0 = f[0].rows(), n1 = f[1].rows();
      A.resize(n0 * n1, P);
      for (Eigen::Index z = 0; z < P; ++z)
        for (Eigen::Index q = 0; q < n1; ++q) A.col(z).segment(q * n0, n0) = g.mag.data()[z] * f[1](q, z) * f[0].col(z);
    } else {
      A = f[0] * Eigen::Map<const Eigen::VectorXd>(g.mag.data(), P).asDiagonal();
    }
    const Eigen::MatrixXd Ks = detail::spatialFactorOf(p);
    Eigen::MatrixXd maps;
    core::patchKernelMaps<double>(A, pixels.cols, pixels.rows, patches, p.grid.patch_size, Ks, Ks, maps);
    maps *= detail::contrastScalesOf(g.mag, patches, p).asDiagonal();
    return maps;
  }

  static double multiplyAdds(const GradientKDESParams& p, const Plan& plan, int width, int height,
                             const std::vector<core::GridPatch>& grid_patches) {
    const double P = static_cast<double>(width) * height;
    const double filt = p.sigma_edge > 0 ? 4.0 * std::ceil(p.sigma_edge) + 1 : 5;
    double madds = 2 * filt * filt * P;  // two 2-D correlations
    double attr = 0;
    for (int n : attributeSizes(p)) attr += static_cast<double>(n) * n;
    madds += P * (attr + plan.attributeRows());
    return madds + detail::tiledMapMadds(plan, grid_patches, height, p.grid.patch_size, p.grid.step);
  }
};

template class DenseImageDescriptor<GradientKDESParams>;

}  // namespace kdes::image
