#pragma once
#include <omp.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <vector>

#include "kdes/core/window_moments.h"
#include "kdes/features/depth_normals.h"

namespace kdes {

template <typename PointInT, typename PointOutT>
bool DepthNormalEstimation<PointInT, PointOutT>::initCompute() {
  const char* name = this->getClassName().c_str();
  if (this->input_ && !this->input_->isOrganized()) {
    PCL_ERROR("[kdes::%s::initCompute] input cloud must be organized (height > 1).\n", name);
    return false;
  }
  // Input set and not empty, surface_ defaulting to the input (k = 1, see the constructor).
  if (!pcl::Feature<PointInT, PointOutT>::initCompute()) return false;
  bool ok = true;
  if (this->surface_ != this->input_) {
    PCL_ERROR("[kdes::%s::initCompute] a separate search surface is not supported.\n", name);
    ok = false;
  } else if (half_window_ < 1 || !(depth_band_ > 0) || min_neighbours_ < 3) {
    PCL_ERROR("[kdes::%s::initCompute] need half window >= 1, depth band > 0, min neighbours >= 3.\n", name);
    ok = false;
  }
  if (!ok) this->deinitCompute();
  return ok;
}

template <typename PointInT, typename PointOutT>
void DepthNormalEstimation<PointInT, PointOutT>::computeFeature(PointCloudOut& output) {
  const auto& cloud = *this->input_;
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  const auto& idx = *this->indices_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int n_out = static_cast<int>(idx.size());
  bool all_ok = true;
  const int threads = threads_ == 0 ? omp_get_num_procs() : static_cast<int>(threads_);
  // Depth of every pixel as the band test sees it (see setDepthQuantum), and the points as
  // packed x, y, z floats, computed once instead of once per window visit (the rounding to
  // the quantum is a libm call and a division): identical values, about 121x fewer.
  const double inv_q = depth_quantum_ > 0 ? 1.0 / depth_quantum_ : 0.0;
  auto depthOf = [inv_q](float z) {
    return inv_q > 0 ? std::nearbyint(static_cast<double>(z) * inv_q) / inv_q : static_cast<double>(z);
  };
  const std::size_t npix = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  core::BandWindowGrid grid(W, H, half_window_);
  for (std::size_t k = 0; k < npix; ++k) {
    const PointInT& q = cloud[k];
    grid.set(k, q.x, q.y, q.z, depthOf(q.z));
  }
  // Output positions in groups of four: four consecutive pixels of one row (the usual
  // case, every pixel in order) take one vectorised moments call (core/window_moments.h,
  // bit-identical to one centre at a time), any other group one call per pixel.
  const int n_groups = (n_out + 3) / 4;
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads) reduction(&& : all_ok)
  for (int g = 0; g < n_groups; ++g) {
    const int i0 = 4 * g, lanes = std::min(4, n_out - i0);
    core::WindowMoments mom[4];
    {
      const int p0 = idx[i0];
      bool run = lanes > 1 && p0 % W + lanes <= W;
      for (int l = 1; run && l < lanes; ++l) run = idx[i0 + l] == p0 + l;
      if (run) {
        grid.moments(p0 / W, p0 % W, lanes, depth_band_, mom);
      } else {
        for (int l = 0; l < lanes; ++l) grid.moments(idx[i0 + l] / W, idx[i0 + l] % W, 1, depth_band_, mom + l);
      }
    }
    for (int l = 0; l < lanes; ++l) {
      const int i = i0 + l;
      PointOutT& out = output[i];
      const int pix = idx[i];
      const PointInT& c = cloud[pix];
      bool ok = false;
      if (std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z) && c.z > 0) {
        // First and second moments of the band's points relative to the centre (small
        // numbers, so the centred scatter below loses nothing).
        const core::WindowMoments& m = mom[l];
        const int n = m.n;
        double xx = m.xx, xy = m.xy, xz = m.xz, yy = m.yy, yz = m.yz, zz = m.zz;
        const double sx = m.sx, sy = m.sy, sz = m.sz;
        if (n >= min_neighbours_) {
          const double mx = sx / n, my = sy / n, mz = sz / n;
          xx -= n * mx * mx, xy -= n * mx * my, xz -= n * mx * mz;
          yy -= n * my * my, yz -= n * my * mz, zz -= n * mz * mz;
          Eigen::Matrix3d C;
          C << xx, xy, xz, xy, yy, yz, xz, yz, zz;
          // Closed-form 3 x 3 solver (Eigen's computeDirect, several times cheaper) when the
          // smallest eigenvalue is well separated (gap > 1e-4 of the largest): then its
          // eigenvector's error is about 1e-16 / 1e-4 relative, far below float rounding.
          // Otherwise (lines, isotropic blobs: the normal is ill-conditioned) the iterative
          // QR solver, as before.
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
          es.computeDirect(C);
          {
            const Eigen::Vector3d& e = es.eigenvalues();
            if (es.info() != Eigen::Success || !(e[1] - e[0] > 1e-4 * std::fabs(e[2]))) es.compute(C);
          }
          Eigen::Vector3d nv = es.eigenvectors().col(0);
          const double dd = nv.dot(Eigen::Vector3d(c.x, c.y, c.z));
          const bool away = orientation_ == NormalOrientation::AwayFromSensor;
          if ((away && dd < 0) || (!away && dd > 0)) nv = -nv;
          const Eigen::Vector3d ev = es.eigenvalues();
          const double sum = ev.sum();
          out.normal_x = static_cast<float>(nv.x());
          out.normal_y = static_cast<float>(nv.y());
          out.normal_z = static_cast<float>(nv.z());
          out.curvature = sum > 0 ? static_cast<float>(std::max(0.0, ev[0]) / sum) : 0.f;
          ok = true;
        }
      }
      if (!ok) {
        out.normal_x = out.normal_y = out.normal_z = out.curvature = nan;
        all_ok = false;
      }
    }
  }
  output.is_dense = all_ok;
}

}  // namespace kdes

#define PCL_INSTANTIATE_DepthNormalEstimation(T, NT) template class kdes::DepthNormalEstimation<T, NT>;
