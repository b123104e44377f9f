#include "kdes/image/dense_image_kdes.h"

#include <omp.h>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace kdes::image {

namespace {

// For the duration of one compute(): the calling thread only (Eigen's products would
// otherwise spawn OpenMP threads inside a frame; parallelise over frames instead), and
// denormals flushed to zero (products of small transformed kernel values reach 1e-38,
// where x86 slows down ~100x; their contribution is below float resolution). Restores
// the caller's OpenMP thread count and floating-point control word.
class ComputeScope {
 public:
  ComputeScope() : threads_(omp_get_max_threads()) {
    omp_set_num_threads(1);
#if defined(__SSE__)
    csr_ = _mm_getcsr();
    _mm_setcsr(csr_ | 0x8040u);  // FTZ | DAZ
#endif
  }
  ~ComputeScope() {
#if defined(__SSE__)
    _mm_setcsr(csr_);
#endif
    omp_set_num_threads(threads_);
  }
  ComputeScope(const ComputeScope&) = delete;
  ComputeScope& operator=(const ComputeScope&) = delete;

 private:
  int threads_;
  unsigned csr_ = 0;
};

// The image size and positions (patch centres), values dim x N zeros.
void startOutput(LocalDescriptors& out, const std::vector<core::GridPatch>& patches, int width, int height, int dim) {
  out.image_width = width;
  out.image_height = height;
  const Eigen::Index n = static_cast<Eigen::Index>(patches.size());
  out.values = Eigen::MatrixXf::Zero(dim, n);
  out.positions.resize(2, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out.positions(0, i) = patches[static_cast<std::size_t>(i)].cx;
    out.positions(1, i) = patches[static_cast<std::size_t>(i)].cy;
  }
}

}  // namespace

std::vector<core::GridPatch> maskedGrid(int width, int height, const GridParams& grid, const cv::Mat& mask) {
  std::vector<core::GridPatch> all = core::denseGrid(width, height, grid.patch_size, grid.step);
  if (mask.empty()) return all;
  const double need = std::pow(static_cast<double>(grid.patch_size), 1.5);
  cv::Mat integral;
  cv::Mat ones = mask != 0;
  cv::integral(ones / 255, integral, CV_32S);
  std::vector<core::GridPatch> kept;
  for (const auto& g : all) {
    const int x1 = g.x + grid.patch_size, y1 = g.y + grid.patch_size;
    const int count = integral.at<int>(y1, x1) - integral.at<int>(g.y, x1) - integral.at<int>(y1, g.x) +
                      integral.at<int>(g.y, g.x);
    if (count > need) kept.push_back(g);
  }
  return kept;
}

DenseImageKDES::~DenseImageKDES() = default;

void DenseImageKDES::setProjection(const Eigen::MatrixXd& E) {
  if (E.cols() != basisSize())
    throw std::invalid_argument(std::string(name_) + "::setProjection: expected " + std::to_string(basisSize()) +
                                " columns, got " + std::to_string(E.cols()));
  useProjection(std::make_shared<const core::KernelPCAProjection>(core::projectionFromMatrix(E)));
}

void DenseImageKDES::learnProjection(const std::string& key,
                                     const std::function<std::vector<Eigen::MatrixXd>()>& basis_factors, int dim,
                                     core::KpcaNormalization normalization) {
  std::ostringstream full;
  full << key << ":d" << dim << ":" << (normalization == core::KpcaNormalization::Package ? "package" : "paper");
  useProjection(core::cachedProjection(
      full.str(), [&] { return core::learnKernelPCAKronecker(basis_factors(), dim, normalization); }));
}

void DenseImageKDES::useProjection(std::shared_ptr<const core::KernelPCAProjection> projection) {
  projection_ = std::move(projection);
  planProjection();
}

void DenseImageKDES::compute(const cv::Mat& image, const cv::Mat& mask, LocalDescriptors& out) const {
  const ComputeScope scope;
  const ConvertedImage in = convert(image, mask);
  const int W = in.pixels.cols, H = in.pixels.rows;
  const std::vector<core::GridPatch> patches = maskedGrid(W, H, grid(), in.mask);
  startOutput(out, patches, W, H, projection_->dim());
  if (patches.empty()) return;
  describe(in.pixels, patches, out.values);
}

LocalDescriptors DenseImageKDES::compute(const cv::Mat& image, const cv::Mat& mask) const {
  LocalDescriptors out;
  compute(image, mask, out);
  return out;
}

Eigen::MatrixXd DenseImageKDES::rawKernelMaps(const cv::Mat& image, const cv::Mat& mask) const {
  const ConvertedImage in = convert(image, mask);
  const std::vector<core::GridPatch> patches = maskedGrid(in.pixels.cols, in.pixels.rows, grid(), in.mask);
  if (patches.empty()) return Eigen::MatrixXd(basisSize(), 0);
  return kernelMaps(in.pixels, patches);
}

double DenseImageKDES::flopsPerFrame(int width, int height) const {
  return 2.0 * multiplyAdds(width, height, core::denseGrid(width, height, grid().patch_size, grid().step));
}

}  // namespace kdes::image
