#pragma once
// SpinKDES: the spin (normal) kernel descriptor of Bo, Ren, Fox, "Depth Kernel
// Descriptors for Object Recognition" (IROS 2011; package kdes_2.0 normalkdes_dense), as a
// pcl::FeatureFromNormals.
//
// For a keypoint p0 with normal n0, each region point p with normal n gives
//   eta  = n0 . (p - p0),   zeta = sqrt(max(0, ||p - p0||^2 - eta^2)),
//   beta = acos(n0 . n) (n normalised, the cosine clamped to [-1, 1]), used as (sin, cos).
// The kernel map is the mean over the points of the angle kernel (50 points around the
// circle, gamma 3) times the spin-coordinate kernel (10 x 5 grid over
// [-0.05, 0.05] x [0, 0.05] m, gamma 300), 2500 values, projected to 200 by kernel PCA
// (core/spin_kernel.h). Region: the points within the search radius (package 5 cm;
// paper 4 cm) of p0 inside the 40 px window (organized surface), described when it holds
// at least 11 points (package: more than 10), at most 256 sampled (paper: 200; 0 = all,
// the golden `_det` variant).
//
// Normals come from setInputNormals (one per surface point), e.g. DepthNormalEstimation.
// A NaN normal is treated as the zero vector by default, as the package stores missing
// normals (beta = 90 degrees for such a neighbour; eta = 0 for such a keypoint); with
// setSkipInvalidNormals(true) such neighbours are dropped and such keypoints give NaN.
#include <memory>

#include "kdes/core/kpca.h"
#include "kdes/core/spin_kernel.h"
#include "kdes/features/cloud_kdes_base.h"
#include "kdes/features/kernel_pca_projected.h"
#include "kdes/features/point_types.h"

namespace kdes {

/** \brief Spin (normal) kernel descriptor (Bo, Ren, Fox, IROS 2011) of each keypoint of a
  * cloud with normals; see the file comment for the maths and cloud_kdes_base.h for
  * keypoints, regions and NaN.
  * \tparam PointInT input and surface point type (x, y, z)
  * \tparam PointNT normal type (normal_x, normal_y, normal_z), one per surface point
  * \tparam PointOutT output type; must hold getDimension() floats (default 200)
  */
template <typename PointInT, typename PointNT, typename PointOutT = SpinKDESSignature200>
class SpinKDES
    : public CloudKDESBase<PointInT, PointOutT, pcl::FeatureFromNormals<PointInT, PointNT, PointOutT>>,
      public KernelPCAProjected {
 public:
  using Ptr = std::shared_ptr<SpinKDES<PointInT, PointNT, PointOutT>>;
  using ConstPtr = std::shared_ptr<const SpinKDES<PointInT, PointNT, PointOutT>>;
  using Base = CloudKDESBase<PointInT, PointOutT, pcl::FeatureFromNormals<PointInT, PointNT, PointOutT>>;
  using PointCloudOut = typename Base::PointCloudOut;

  /** \brief Package defaults: dimension 200 (kdesdim), search radius 5 cm, at most 256
    * points (maxsample), regions of 10 points or fewer give NaN (more than minsample = 10).
    */
  SpinKDES() : Base("SpinKDES", 0.05, 256, 11), KernelPCAProjected(200) {}

  /** \brief The paper's region: search radius 4 cm, at most 200 points. */
  void usePaperRegion() {
    this->search_radius_ = 0.04;
    max_points_ = 200;
  }
  /** \brief Treatment of NaN normals (file comment).
    * \param[in] on false (default): a NaN normal counts as the zero vector; true: such
    * neighbours are dropped and such keypoints give NaN
    */
  void setSkipInvalidNormals(bool on) { skip_invalid_normals_ = on; }
  /** \brief Whether NaN normals are skipped. */
  bool getSkipInvalidNormals() const { return skip_invalid_normals_; }

  /** \brief Angle and spin-coordinate kernels (basis sizes and widths, core/spin_kernel.h).
    * \param[in] p kernel parameters (package defaults)
    */
  void setKernelParams(const core::SpinKernelParams& p) { params_ = p; }
  /** \brief Angle and spin-coordinate kernels. */
  const core::SpinKernelParams& getKernelParams() const { return params_; }
  /** \brief The projection compute() uses with the current parameters (set, or learned once and cached). */
  std::shared_ptr<const core::KernelPCAProjection> projection() const;

 protected:
  bool checkParameters() override;
  /** \brief Describes every keypoint (called by compute() after initCompute()). */
  void computeFeature(PointCloudOut& output) override;

 private:
  bool skip_invalid_normals_ = false;
  core::SpinKernelParams params_;
  using Base::max_points_;
  using Base::min_points_;
  std::string map_key_;
  std::shared_ptr<const core::SpinKernelMap> map_;
};

}  // namespace kdes

#ifdef PCL_NO_PRECOMPILE
#include "kdes/features/impl/spin_kdes.hpp"
#endif
