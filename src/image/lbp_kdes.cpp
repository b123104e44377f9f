#include "kdes/image/lbp_kdes.h"

#include <cmath>
#include <ostream>
#include <stdexcept>

#include "dense_image_descriptor_impl.h"
#include "pixel_arrays.h"
#include "projection_plan.h"

namespace kdes::image {

namespace {

constexpr const char* kWho = "LBPKDES";
constexpr int kBits = 8;

void checkParams(const LBPKDESParams& p) {
  if (p.grid.patch_size < 3 || p.grid.step < 1) throw std::invalid_argument("LBPKDES: bad patch size or step");
  if (p.spatial_grid < 1 || !(p.gamma_b > 0) || !(p.gamma_s > 0))
    throw std::invalid_argument("LBPKDES: bad basis parameters");
  if (!(p.contrast > 0) || !(p.paper_epsilon >= 0)) throw std::invalid_argument("LBPKDES: bad contrast/epsilon");
}

std::vector<Eigen::MatrixXd> bitGrams(double gamma_b) {
  Eigen::MatrixXd K(2, 2);
  const double e = std::exp(-gamma_b);
  K << 1.0, e, e, 1.0;
  return std::vector<Eigen::MatrixXd>(kBits, K);
}

struct Attributes {
  Eigen::Array<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> pattern;  // H x W
  Eigen::ArrayXXd stddev;
};

// lbp_trans.m: neighbours by 3 x 3 correlation with zero padding, in row-major window order.
Attributes lbpAttributes(const Eigen::ArrayXXd& I) {
  const Eigen::Index H = I.rows(), W = I.cols();
  static const int dy[kBits] = {-1, -1, -1, 0, 0, 1, 1, 1};
  static const int dx[kBits] = {-1, 0, 1, -1, 1, -1, 0, 1};
  Attributes a;
  a.pattern.resize(H, W);
  a.stddev.resize(H, W);
  for (Eigen::Index x = 0; x < W; ++x)
    for (Eigen::Index y = 0; y < H; ++y) {
      const double c = I(y, x);
      double v[kBits + 1];
      unsigned p = 0;
      for (int k = 0; k < kBits; ++k) {
        const Eigen::Index yy = y + dy[k], xx = x + dx[k];
        v[k] = (yy >= 0 && yy < H && xx >= 0 && xx < W) ? I(yy, xx) : 0.0;
        if (v[k] >= c) p |= 1u << k;
      }
      v[kBits] = c;
      double mean = 0;
      for (double t : v) mean += t;
      mean /= kBits + 1;
      double ss = 0;
      for (double t : v) ss += (t - mean) * (t - mean);
      a.pattern(y, x) = static_cast<std::uint8_t>(p);
      a.stddev(y, x) = std::sqrt(ss / kBits);
    }
  return a;
}

}  // namespace

std::vector<Eigen::MatrixXd> lbpBasisFactors(const LBPKDESParams& p) {
  checkParams(p);
  std::vector<Eigen::MatrixXd> f = bitGrams(p.gamma_b);
  const Eigen::MatrixXd Ks = detail::spatialGram(p.spatial_grid, p.gamma_s);
  f.push_back(Ks);
  f.push_back(Ks);
  return f;
}

void lbpPatterns(const cv::Mat& values, cv::Mat& pattern, cv::Mat& stddev) {
  const Attributes a = lbpAttributes(detail::toEigen(values));
  pattern.create(values.rows, values.cols, CV_8UC1);
  stddev.create(values.rows, values.cols, CV_64FC1);
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x) {
      pattern.at<std::uint8_t>(y, x) = a.pattern(y, x);
      stddev.at<double>(y, x) = a.stddev(y, x);
    }
}

template <>
struct detail::DescriptorTraits<LBPKDESParams> {
  using Plan = PatternPlan;
  static constexpr const char* kName = kWho;

  static void writeKey(std::ostream& key, const LBPKDESParams& p) {
    key << "lbp:gb" << p.gamma_b << ":s" << p.spatial_grid << ":gs" << p.gamma_s;
  }

  static void check(const LBPKDESParams& p) { checkParams(p); }

  static std::vector<Eigen::MatrixXd> basisFactors(const LBPKDESParams& p) { return lbpBasisFactors(p); }

  static int basisSize(const LBPKDESParams& p) {
    return kLbpPatterns * p.spatial_grid * p.spatial_grid;
  }

  static Plan plan(const core::KernelPCAProjection& projection, const LBPKDESParams& p) {
    const Eigen::MatrixXd Ks = detail::spatialFactorOf(p);
    return detail::makePatternPlan(projection, bitGrams(p.gamma_b), Ks, Ks);
  }

  static ConvertedImage convert(const LBPKDESParams& p, const cv::Mat& image, const cv::Mat& mask) {
    return convertToScalar(image, mask, p.resize, kWho);
  }

  static void describe(const LBPKDESParams& params, const Plan& plan, const cv::Mat& pixels,
                       const std::vector<core::GridPatch>& patches, Eigen::MatrixXf& values) {
    const Attributes a = lbpAttributes(detail::toEigen(pixels));
    const int ps = params.grid.patch_size, np = plan.n_patterns;
    const int npairs = static_cast<int>(plan.pair_a.size());
    const Eigen::ArrayXXf w = a.stddev.cast<float>();
    Eigen::MatrixXf Hist = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(np) * npairs,
                                                 static_cast<Eigen::Index>(patches.size()));
    // Spatial weight of each (row offset, column offset, pair), shared by all patches.
    Eigen::MatrixXf spatial(npairs, ps * ps);
    for (int c = 0; c < ps; ++c)
      for (int i = 0; i < ps; ++i)
        for (int j = 0; j < npairs; ++j) spatial(j, i + ps * c) = plan.Ky(i, plan.pair_a[j]) * plan.Kx(c, plan.pair_b[j]);
    for (std::size_t k = 0; k < patches.size(); ++k) {
      const auto& g = patches[k];
      float* h = Hist.data() + static_cast<Eigen::Index>(k) * Hist.rows();
      for (int c = 0; c < ps; ++c)
        for (int i = 0; i < ps; ++i) {
          const int p = a.pattern(g.y + i, g.x + c);
          const float wz = w(g.y + i, g.x + c);
          const float* sp = spatial.data() + static_cast<Eigen::Index>(i + ps * c) * npairs;
          for (int j = 0; j < npairs; ++j) h[p + np * j] += wz * sp[j];
        }
    }
    values.noalias() = plan.Q * Hist;
    values *= detail::contrastScalesOf(a.stddev, patches, params).cast<float>().asDiagonal();
  }

  static Eigen::MatrixXd kernelMaps(const LBPKDESParams& params, const cv::Mat& pixels, const std::vector<core::GridPatch>& patches) {
    const int ps = params.grid.patch_size, ns = params.spatial_grid;
    Eigen::MatrixXd maps(basisSize(params), static_cast<Eigen::Index>(patches.size()));
    const Attributes a = lbpAttributes(detail::toEigen(pixels));
    Eigen::MatrixXd Kp(kLbpPatterns, kLbpPatterns);
    for (int q = 0; q < kLbpPatterns; ++q)
      for (int p = 0; p < kLbpPatterns; ++p) Kp(q, p) = std::exp(-params.gamma_b * __builtin_popcount(static_cast<unsigned>(p ^ q)));
    const Eigen::MatrixXd Ks = detail::spatialFactorOf(params);
    const Eigen::VectorXd scale = detail::contrastScalesOf(a.stddev, patches, params);
    for (std::size_t k = 0; k < patches.size(); ++k) {
      const auto& g = patches[k];
      Eigen::MatrixXd Hraw = Eigen::MatrixXd::Zero(kLbpPatterns, ns * ns);
      for (int c = 0; c < ps; ++c)
        for (int i = 0; i < ps; ++i) {
          const int p = a.pattern(g.y + i, g.x + c);
          const double wz = a.stddev(g.y + i, g.x + c);
          for (int bb = 0; bb < ns; ++bb)
            for (int aa = 0; aa < ns; ++aa) Hraw(p, aa + ns * bb) += wz * Ks(i, aa) * Ks(c, bb);
        }
      const Eigen::MatrixXd R = scale[static_cast<Eigen::Index>(k)] * (Kp * Hraw);
      maps.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::VectorXd>(R.data(), R.size());
    }
    return maps;
  }

  static double multiplyAdds(const LBPKDESParams& p, const Plan& plan, int width, int height,
                             const std::vector<core::GridPatch>& patches) {
    const double ps2 = static_cast<double>(p.grid.patch_size) * p.grid.patch_size;
    const double npairs = static_cast<double>(plan.pair_a.size());
    double madds = 10.0 * width * height;  // patterns and standard deviations
    madds += static_cast<double>(patches.size()) *
             (ps2 * npairs + static_cast<double>(plan.Q.rows()) * static_cast<double>(plan.Q.cols()));
    return madds;
  }
};

template class DenseImageDescriptor<LBPKDESParams>;

}  // namespace kdes::image
