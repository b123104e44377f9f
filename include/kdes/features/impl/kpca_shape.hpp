#pragma once
#include "kdes/core/sampling.h"
#include "kdes/features/impl/cloud_kdes_base.hpp"
#include "kdes/features/kpca_shape.h"

namespace kdes {

template <typename PointInT, typename PointOutT>
bool KPCAShape<PointInT, PointOutT>::initCompute() {
  if (!this->initCloudCompute(true)) return false;
  bool ok = this->checkDimension(options_.num_eigenvalues);
  if (ok && !(gamma_ > 0)) {
    PCL_ERROR("[kdes::%s::initCompute] gamma must be positive.\n", this->getClassName().c_str());
    ok = false;
  }
  if (ok && max_points_ < 0) {
    PCL_ERROR("[kdes::%s::initCompute] max points must be >= 0 (0 = all).\n", this->getClassName().c_str());
    ok = false;
  }
  if (!ok) this->deinitCompute();
  return ok;
}

template <typename PointInT, typename PointOutT>
void KPCAShape<PointInT, PointOutT>::computeFeature(PointCloudOut& output) {
  const auto& surf = *this->surface_;
  const auto& in = *this->input_;
  const std::size_t K = this->keypoint_input_.size();
  std::vector<char> described(K, 0);
#pragma omp parallel num_threads(this->resolvedThreads())
  {
    std::vector<int> region;
    std::vector<float> sqr;
    Eigen::Matrix3Xd pts;
    core::IndexSampler sampler(core::SampleMode::Sorted);
    std::vector<int> pick;
#pragma omp for schedule(dynamic, 4)
    for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(K); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const int s = this->keypoint_surface_[i];
      const PointInT& p0 = in[this->keypoint_input_[i]];
      if (s < 0 || !this->isFinite(p0)) continue;
      this->gatherRegion(i, this->search_radius_, region, sqr);
      const int n = static_cast<int>(region.size());
      if (n < std::max(1, min_points_)) continue;
      sampler.sample(n, max_points_ == 0 ? n : max_points_,
                     core::deriveSeed(this->seed_, static_cast<std::uint64_t>(s)), pick);
      pts.resize(3, static_cast<Eigen::Index>(pick.size()));
      for (std::size_t k = 0; k < pick.size(); ++k) {
        const PointInT& q = surf[region[pick[k]]];
        pts.col(static_cast<Eigen::Index>(k)) << double(q.x) - p0.x, double(q.y) - p0.y, double(q.z) - p0.z;
      }
      if (options_.max_degree < 0)
        core::localKernelEigenvaluesExact(pts, gamma_, options_, output[i].histogram);
      else
        core::localKernelEigenvalues(pts, gamma_, options_, output[i].histogram);
      described[i] = 1;
    }
  }
  output.is_dense = true;
  for (std::size_t i = 0; i < K; ++i)
    if (!described[i]) {
      this->setNaN(output[i]);
      output.is_dense = false;
    }
}

}  // namespace kdes
