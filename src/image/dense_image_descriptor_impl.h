#pragma once
// Internal to the image layer: the members of DenseImageDescriptor<Params>
// (kdes/image/dense_image_kdes.h), written once over detail::DescriptorTraits<Params>.
// A descriptor's source file specialises DescriptorTraits (and PlanOf) for its Params,
// includes this file, and instantiates the class:
//
//   template <> struct detail::DescriptorTraits<P> {
//     using Plan = ...;                        // what planProjection() derives (FactorPlan, ...)
//     static constexpr const char* kName;      // the class name, for error messages
//     static void check(const P&);             // throws std::invalid_argument
//     static void writeKey(std::ostream&, const P&);   // cache key of the basis (no dim)
//     static std::vector<Eigen::MatrixXd> basisFactors(const P&);
//     static int basisSize(const P&);
//     static Plan plan(const core::KernelPCAProjection&, const P&);
//     static ConvertedImage convert(const P&, const cv::Mat& image, const cv::Mat& mask);
//     static void describe(const P&, const Plan&, const cv::Mat& pixels,
//                          const std::vector<core::GridPatch>&, Eigen::MatrixXf& values);
//     static Eigen::MatrixXd kernelMaps(const P&, const cv::Mat& pixels,
//                                       const std::vector<core::GridPatch>&);
//     static double multiplyAdds(const P&, const Plan&, int width, int height,
//                                const std::vector<core::GridPatch>&);
//   };
//   template class DenseImageDescriptor<P>;
#include <memory>
#include <sstream>
#include <utility>

#include "kdes/image/dense_image_kdes.h"

namespace kdes::image {

namespace detail {
template <class Params>
struct DescriptorTraits;

template <class Params>
struct PlanOf : DescriptorTraits<Params>::Plan {
  using Plan = typename DescriptorTraits<Params>::Plan;
  explicit PlanOf(Plan plan) : Plan(std::move(plan)) {}
};
}  // namespace detail

template <class Params>
DenseImageDescriptor<Params>::DenseImageDescriptor(const Params& params)
    : DenseImageKDES(detail::DescriptorTraits<Params>::kName) {
  setParams(params);
}

template <class Params>
void DenseImageDescriptor<Params>::setParams(const Params& params) {
  using Traits = detail::DescriptorTraits<Params>;
  Traits::check(params);
  params_ = params;
  std::ostringstream key;
  key.precision(17);
  Traits::writeKey(key, params_);
  learnProjection(key.str(), [this] { return Traits::basisFactors(params_); }, params_.dim, params_.normalization);
}

template <class Params>
int DenseImageDescriptor<Params>::basisSize() const {
  return detail::DescriptorTraits<Params>::basisSize(params_);
}

template <class Params>
void DenseImageDescriptor<Params>::planProjection() {
  plan_ = std::make_shared<const detail::PlanOf<Params>>(detail::DescriptorTraits<Params>::plan(projection(), params_));
}

template <class Params>
ConvertedImage DenseImageDescriptor<Params>::convert(const cv::Mat& image, const cv::Mat& mask) const {
  return detail::DescriptorTraits<Params>::convert(params_, image, mask);
}

template <class Params>
void DenseImageDescriptor<Params>::describe(const cv::Mat& pixels, const std::vector<core::GridPatch>& patches,
                                            Eigen::MatrixXf& values) const {
  detail::DescriptorTraits<Params>::describe(params_, *plan_, pixels, patches, values);
}

template <class Params>
Eigen::MatrixXd DenseImageDescriptor<Params>::kernelMaps(const cv::Mat& pixels,
                                                         const std::vector<core::GridPatch>& patches) const {
  return detail::DescriptorTraits<Params>::kernelMaps(params_, pixels, patches);
}

template <class Params>
double DenseImageDescriptor<Params>::multiplyAdds(int width, int height,
                                                  const std::vector<core::GridPatch>& grid_patches) const {
  return detail::DescriptorTraits<Params>::multiplyAdds(params_, *plan_, width, height, grid_patches);
}

}  // namespace kdes::image
