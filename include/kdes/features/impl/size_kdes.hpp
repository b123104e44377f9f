#pragma once
#include <omp.h>

#include <sstream>

#include "kdes/core/basis.h"
#include "kdes/core/kernels.h"
#include "kdes/core/sampling.h"
#include "kdes/features/impl/cloud_kdes_base.hpp"
#include "kdes/features/size_kdes.h"

namespace kdes {

template <typename PointInT, typename PointOutT>
Eigen::VectorXd SizeKDES<PointInT, PointOutT>::basis() const {
  return core::linspace(basis_lo_, basis_hi_, basis_n_);
}

template <typename PointInT, typename PointOutT>
std::shared_ptr<const core::KernelPCAProjection> SizeKDES<PointInT, PointOutT>::projection() const {
  if (projection_) return projection_;
  std::ostringstream key;
  key.precision(17);
  key << "size:u" << basis_lo_ << ":" << basis_hi_ << ":" << basis_n_ << ":g" << gamma_ << ":d" << dim_ << ":"
      << (normalization_ == core::KpcaNormalization::Package ? "package" : "paper");
  const Eigen::VectorXd u = basis();
  const double gamma = gamma_;
  const int dim = dim_;
  const auto norm = normalization_;
  return core::cachedProjection(key.str(), [u, gamma, dim, norm] {
    const Eigen::MatrixXd U = u.transpose();
    return core::learnKernelPCA(core::gaussianKernel(U, U, gamma), dim, norm);
  });
}

template <typename PointInT, typename PointOutT>
std::shared_ptr<const core::SizeKernelTable> SizeKDES<PointInT, PointOutT>::table(
    const std::shared_ptr<const core::KernelPCAProjection>& E) {
  std::ostringstream key;
  key.precision(17);
  key << E.get() << ":" << basis_lo_ << ":" << basis_hi_ << ":" << basis_n_ << ":" << gamma_ << ":" << table_step_;
  if (!table_ || key.str() != table_key_) {
    table_ = std::make_shared<core::SizeKernelTable>(basis(), gamma_, E->E, table_step_ > 0 ? table_step_ : 1.0);
    table_key_ = key.str();
  }
  return table_;
}

template <typename PointInT, typename PointOutT>
bool SizeKDES<PointInT, PointOutT>::checkParameters() {
  const char* name = this->getClassName().c_str();
  if (!this->checkDimension(dim_)) return false;
  if (basis_n_ < 1 || !(gamma_ > 0) || dim_ > basis_n_) {
    PCL_ERROR("[kdes::%s::initCompute] need basis size >= dimension >= 1 and gamma > 0.\n", name);
    return false;
  }
  if (projection_ && (projection_->dim() != dim_ || projection_->basisSize() != basis_n_)) {
    PCL_ERROR("[kdes::%s::initCompute] projection is %d x %d, expected %d x %d.\n", name, projection_->dim(),
              projection_->basisSize(), dim_, basis_n_);
    return false;
  }
  return true;
}

template <typename PointInT, typename PointOutT>
void SizeKDES<PointInT, PointOutT>::computeFeature(PointCloudOut& output) {
  const auto E = projection();
  const auto tab = table(E);
  const bool exact = !(table_step_ > 0);
  const auto& surf = *this->surface_;

  // Candidate points of the package definition: every finite surface point.
  std::vector<int> valid;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t s = 0; s < surf.size(); ++s)
    if (this->isFinite(surf[s])) {
      valid.push_back(static_cast<int>(s));
      centroid += surf[s].getVector3fMap().template cast<double>();
    }
  if (!valid.empty()) centroid /= static_cast<double>(valid.size());
  const Eigen::Vector3f ref = reference_ ? *reference_ : Eigen::Vector3f(centroid.cast<float>());

  struct Workspace {
    std::vector<float> d;
    std::vector<int> pick, region;
    std::vector<float> sqr;
    core::IndexSampler sampler{core::SampleMode::Floyd};
    core::SizeKernelTable::Workspace table;
  };
  this->template describeKeypoints<Workspace>(
      output, 8, [&](std::size_t i, int s, const PointInT& p0, float* out, Workspace& ws) {
        const std::uint64_t seed = core::deriveSeed(this->seed_, static_cast<std::uint64_t>(s));
        std::vector<float>& d = ws.d;
        std::vector<int>& pick = ws.pick;
        // Candidates: every finite surface point (package) or the region (paper).
        const bool package = definition_ == SizeDefinition::Package;
        if (!package) {
          this->gatherRegion(i, this->search_radius_, ws.region, ws.sqr);
          if (static_cast<int>(ws.region.size()) < std::max(1, min_points_)) return false;
        }
        const std::vector<int>& candidates = package ? valid : ws.region;
        if (candidates.empty()) return false;
        const int n = static_cast<int>(candidates.size());
        ws.sampler.sample(n, max_points_ == 0 ? n : max_points_, seed, pick);
        d.clear();
        if (package) {
          for (int k : pick) {
            const PointInT& q = surf[candidates[k]];
            const float dx = q.x - p0.x, dy = q.y - p0.y, dz = q.z - p0.z;
            d.push_back(std::sqrt(dx * dx + dy * dy + dz * dz));
          }
        } else {
          for (int k : pick) d.push_back((surf[candidates[k]].getVector3fMap() - ref).norm());
        }
        if (exact)
          tab->exact(d.data(), static_cast<int>(d.size()), out);
        else
          tab->accumulate(d.data(), static_cast<int>(d.size()), out, ws.table);
        return true;
      });
}

}  // namespace kdes

#define PCL_INSTANTIATE_SizeKDES(T, OutT) template class kdes::SizeKDES<T, OutT>;
