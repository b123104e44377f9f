#include "pixel_arrays.h"

#include <cmath>
#include <stdexcept>

#include "kdes/core/basis.h"
#include "kdes/core/kernel_map.h"
#include "kdes/core/kernels.h"

namespace kdes::image::detail {

Eigen::ArrayXXd toEigen(const cv::Mat& values) {
  if (values.type() != CV_64FC1) throw std::invalid_argument("toEigen: expected CV_64FC1");
  Eigen::ArrayXXd a(values.rows, values.cols);
  for (int y = 0; y < values.rows; ++y) {
    const double* row = values.ptr<double>(y);
    for (int x = 0; x < values.cols; ++x) a(y, x) = row[x];
  }
  return a;
}

Eigen::ArrayXXd correlateZeroPad(const Eigen::ArrayXXd& I, const Eigen::MatrixXd& F) {
  const Eigen::Index H = I.rows(), W = I.cols();
  const Eigen::Index hy = F.rows() / 2, hx = F.cols() / 2;
  Eigen::ArrayXXd out = Eigen::ArrayXXd::Zero(H, W);
  for (Eigen::Index u = 0; u < F.rows(); ++u)
    for (Eigen::Index v = 0; v < F.cols(); ++v) {
      const double f = F(u, v);
      if (f == 0.0) continue;
      const Eigen::Index dy = u - hy, dx = v - hx;
      // out(y, x) += f * I(y + dy, x + dx) where both are inside.
      const Eigen::Index y0 = std::max<Eigen::Index>(0, -dy), y1 = std::min<Eigen::Index>(H, H - dy);
      const Eigen::Index x0 = std::max<Eigen::Index>(0, -dx), x1 = std::min<Eigen::Index>(W, W - dx);
      if (y1 <= y0 || x1 <= x0) continue;
      out.block(y0, x0, y1 - y0, x1 - x0) += f * I.block(y0 + dy, x0 + dx, y1 - y0, x1 - x0);
    }
  return out;
}

Eigen::VectorXd patchSums(const Eigen::ArrayXXd& values, const std::vector<core::GridPatch>& patches, int patch_size) {
  // Direct sums (a summed-area table would lose digits on low-contrast patches).
  Eigen::VectorXd out(static_cast<Eigen::Index>(patches.size()));
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const auto& g = patches[i];
    out[static_cast<Eigen::Index>(i)] = values.block(g.y, g.x, patch_size, patch_size).sum();
  }
  return out;
}

void gridKernel(const Eigen::ArrayXf& v, double lo, double step, int n, double gamma, Eigen::MatrixXf& out) {
  const Eigen::Index P = v.size();
  out.resize(n, P);
  const Eigen::ArrayXf d = v - static_cast<float>(lo);
  const Eigen::ArrayXf e0 = (-static_cast<float>(gamma) * d.square()).exp();
  const Eigen::ArrayXf r = (static_cast<float>(2 * gamma * step) * d).exp();
  std::vector<float> c(static_cast<std::size_t>(n));
  for (int k = 1; k < n; ++k) c[static_cast<std::size_t>(k)] = static_cast<float>(std::exp(-gamma * step * step * (2 * k - 1)));
  for (Eigen::Index z = 0; z < P; ++z) {
    float* o = out.data() + z * n;
    float e = e0[z];
    const float rz = r[z];
    o[0] = e;
    for (int k = 1; k < n; ++k) o[k] = e *= rz * c[static_cast<std::size_t>(k)];
  }
}

Eigen::VectorXd contrastScales(const Eigen::ArrayXXd& weights, const std::vector<core::GridPatch>& patches,
                               int patch_size, WeightNormalization mode, double contrast, double epsilon) {
  const Eigen::VectorXd ss = patchSums(weights.square(), patches, patch_size);
  Eigen::VectorXd s(ss.size());
  for (Eigen::Index i = 0; i < ss.size(); ++i)
    s[i] = mode == WeightNormalization::Package ? 1.0 / std::max(std::sqrt(std::max(ss[i], 0.0)), contrast)
                                                : 1.0 / std::sqrt(std::max(ss[i], 0.0) + epsilon);
  return s;
}

Eigen::MatrixXd spatialFactor(int patch_size, int spatial_grid, double gamma_s) {
  return core::spatialKernel1D(patch_size, core::linspace(0.0, 1.0, spatial_grid), gamma_s);
}

Eigen::MatrixXd spatialGram(int spatial_grid, double gamma_s) {
  const Eigen::MatrixXd s = core::linspace(0.0, 1.0, spatial_grid).transpose();
  return core::gaussianKernel(s, s, gamma_s);
}

}  // namespace kdes::image::detail
