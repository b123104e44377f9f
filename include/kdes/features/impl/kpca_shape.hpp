#pragma once
#include "kdes/core/sampling.h"
#include "kdes/features/impl/cloud_kdes_base.hpp"
#include "kdes/features/kpca_shape.h"

namespace kdes {

template <typename PointInT, typename PointOutT>
bool KPCAShape<PointInT, PointOutT>::checkParameters() {
  if (!this->checkDimension(options_.num_eigenvalues)) return false;
  if (!(gamma_ > 0)) {
    PCL_ERROR("[kdes::%s::initCompute] gamma must be positive.\n", this->getClassName().c_str());
    return false;
  }
  return true;
}

template <typename PointInT, typename PointOutT>
void KPCAShape<PointInT, PointOutT>::computeFeature(PointCloudOut& output) {
  const auto& surf = *this->surface_;
  struct Workspace {
    std::vector<int> region;
    std::vector<float> sqr;
    Eigen::Matrix3Xd pts;
    core::IndexSampler sampler{core::SampleMode::Sorted};
    std::vector<int> pick;
  };
  this->template describeKeypoints<Workspace>(
      output, 4, [&](std::size_t i, int s, const PointInT& p0, float* out, Workspace& ws) {
        std::vector<int>& region = ws.region;
        std::vector<int>& pick = ws.pick;
        core::IndexSampler& sampler = ws.sampler;
        this->gatherRegion(i, this->search_radius_, region, ws.sqr);
        const int n = static_cast<int>(region.size());
        if (n < std::max(1, min_points_)) return false;
        sampler.sample(n, max_points_ == 0 ? n : max_points_,
                       core::deriveSeed(this->seed_, static_cast<std::uint64_t>(s)), pick);
        Eigen::Matrix3Xd& pts = ws.pts;
        pts.resize(3, static_cast<Eigen::Index>(pick.size()));
        for (std::size_t k = 0; k < pick.size(); ++k) {
          const PointInT& q = surf[region[pick[k]]];
          pts.col(static_cast<Eigen::Index>(k)) << double(q.x) - p0.x, double(q.y) - p0.y, double(q.z) - p0.z;
        }
        if (options_.max_degree < 0)
          core::localKernelEigenvaluesExact(pts, gamma_, options_, out);
        else
          core::localKernelEigenvalues(pts, gamma_, options_, out);
        return true;
      });
}

}  // namespace kdes

#define PCL_INSTANTIATE_KPCAShape(T, OutT) template class kdes::KPCAShape<T, OutT>;
