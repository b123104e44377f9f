#pragma once
#include <sstream>

#include "kdes/core/basis.h"
#include "kdes/core/kernels.h"
#include "kdes/core/sampling.h"
#include "kdes/features/impl/cloud_kdes_base.hpp"
#include "kdes/features/spin_kdes.h"

namespace kdes {

template <typename PointInT, typename PointNT, typename PointOutT>
std::shared_ptr<const core::KernelPCAProjection> SpinKDES<PointInT, PointNT, PointOutT>::projection() const {
  if (projection_) return projection_;
  const core::SpinKernelParams p = params_;
  std::ostringstream key;
  key.precision(17);
  key << "spin:a" << p.n_angles << ":g" << p.gamma_angle << ":e" << p.n_eta << ":" << p.eta_lo << ":" << p.eta_hi
      << ":z" << p.n_zeta << ":" << p.zeta_lo << ":" << p.zeta_hi << ":g" << p.gamma_spin << ":d" << dim_ << ":"
      << (normalization_ == core::KpcaNormalization::Package ? "package" : "paper");
  const int dim = dim_;
  const auto norm = normalization_;
  return core::cachedProjection(key.str(), [p, dim, norm] {
    // The joint Gram is kron(K_zeta, K_eta, K_angle) (angle fastest): learn it exactly from
    // the factors (seconds for the dense 2500 x 2500 eigenproblem, milliseconds here).
    const Eigen::MatrixXd A = core::spinAngleBasis(p);
    const Eigen::MatrixXd X = core::linspace(p.eta_lo, p.eta_hi, p.n_eta).transpose();
    const Eigen::MatrixXd Y = core::linspace(p.zeta_lo, p.zeta_hi, p.n_zeta).transpose();
    return core::learnKernelPCAKronecker({core::gaussianKernel(A, A, p.gamma_angle),
                                          core::gaussianKernel(X, X, p.gamma_spin),
                                          core::gaussianKernel(Y, Y, p.gamma_spin)},
                                         dim, norm);
  });
}

template <typename PointInT, typename PointNT, typename PointOutT>
bool SpinKDES<PointInT, PointNT, PointOutT>::checkParameters() {
  // Normals given, one per surface point: checked by pcl::FeatureFromNormals::initCompute.
  const char* name = this->getClassName().c_str();
  if (!this->checkDimension(dim_)) return false;
  if (params_.mapSize() < 1 || dim_ < 1 || dim_ > params_.mapSize() || min_points_ < 1) {
    PCL_ERROR("[kdes::%s::initCompute] invalid kernel sizes, dimension or min points.\n", name);
    return false;
  }
  if (projection_ && (projection_->dim() != dim_ || projection_->basisSize() != params_.mapSize())) {
    PCL_ERROR("[kdes::%s::initCompute] projection is %d x %d, expected %d x %d.\n", name, projection_->dim(),
              projection_->basisSize(), dim_, params_.mapSize());
    return false;
  }
  return true;
}

template <typename PointInT, typename PointNT, typename PointOutT>
void SpinKDES<PointInT, PointNT, PointOutT>::computeFeature(PointCloudOut& output) {
  const auto E = projection();
  {
    std::ostringstream key;
    key << E.get();
    if (!map_ || key.str() != map_key_) {
      map_ = std::make_shared<core::SpinKernelMap>(params_, *E);
      map_key_ = key.str();
    }
  }
  const core::SpinKernelMap& kmap = *map_;
  const auto& surf = *this->surface_;
  const auto& normals = *this->normals_;
  auto normalOf = [&](int idx, Eigen::Vector3d& n) {
    const PointNT& pn = normals[idx];
    if (!std::isfinite(pn.normal_x) || !std::isfinite(pn.normal_y) || !std::isfinite(pn.normal_z)) {
      n.setZero();
      return false;
    }
    n = Eigen::Vector3d(pn.normal_x, pn.normal_y, pn.normal_z);
    return true;
  };
  struct Workspace {
    std::vector<int> region, cand;
    std::vector<float> sqr, pts, nrm;
    core::SpinAttributes attrs;
    core::SpinKernelMap::Workspace map;
    core::IndexSampler sampler{core::SampleMode::Sorted};
    std::vector<int> pick;
  };
  this->template describeKeypoints<Workspace>(
      output, 4, [&](std::size_t i, int s, const PointInT& p0, float* out, Workspace& ws) {
        Eigen::Vector3d n0;
        if (!normalOf(s, n0) && skip_invalid_normals_) return false;
        std::vector<int>& region = ws.region;
        this->gatherRegion(i, this->search_radius_, region, ws.sqr);
        if (skip_invalid_normals_) {
          ws.cand.clear();
          Eigen::Vector3d n;
          for (int idx : region)
            if (normalOf(idx, n)) ws.cand.push_back(idx);
          region.swap(ws.cand);
        }
        const int count = static_cast<int>(region.size());
        if (count < min_points_) return false;
        core::IndexSampler& sampler = ws.sampler;
        std::vector<int>& pick = ws.pick;
        sampler.sample(count, max_points_ == 0 ? count : max_points_,
                       core::deriveSeed(this->seed_, static_cast<std::uint64_t>(s)), pick);
        // Packed points and normals of the sample (a NaN normal as the zero vector), then all
        // attributes at once (core::spinAttributes, identical to spinAttribute per point).
        const int np = static_cast<int>(pick.size());
        ws.pts.resize(3 * static_cast<std::size_t>(np));
        ws.nrm.resize(3 * static_cast<std::size_t>(np));
        for (int k = 0; k < np; ++k) {
          const int idx = region[pick[k]];
          const PointInT& q = surf[idx];
          const PointNT& pn = normals[idx];
          float* pk = ws.pts.data() + 3 * k;
          float* nk = ws.nrm.data() + 3 * k;
          pk[0] = q.x, pk[1] = q.y, pk[2] = q.z;
          if (std::isfinite(pn.normal_x) && std::isfinite(pn.normal_y) && std::isfinite(pn.normal_z))
            nk[0] = pn.normal_x, nk[1] = pn.normal_y, nk[2] = pn.normal_z;
          else
            nk[0] = nk[1] = nk[2] = 0.f;
        }
        const double c0[3] = {p0.x, p0.y, p0.z}, m0[3] = {n0.x(), n0.y(), n0.z()};
        core::spinAttributes(c0, m0, ws.pts.data(), ws.nrm.data(), np, ws.attrs);
        kmap.describe(ws.attrs, out, ws.map);
        return true;
      });
}

}  // namespace kdes

#define PCL_INSTANTIATE_SpinKDES(T, NT, OutT) template class kdes::SpinKDES<T, NT, OutT>;
