#pragma once
// SizeKDES: the size kernel descriptor of Bo, Ren, Fox, "Depth Kernel Descriptors for
// Object Recognition" (IROS 2011), as a pcl::Feature.
//
// A set of distances {d_p} is compared with another by the match kernel
//   K(P, Q) = sum_p sum_q exp(-gamma (d_p - d_q)^2),
// made finite by evaluating the kernel against basis distances u_j (kernel map
// r_j = (1/n) sum_p exp(-gamma (d_p - u_j)^2)) and projecting r on the top `dim` kernel-PCA
// eigenvectors of the basis Gram matrix: F = E r.
//
// Two definitions of the distances:
// - Package (default, kdes_2.0 sizekdes_dense): each keypoint p0 is a reference point and
//   d_p = ||p - p0|| for up to 1600 seeded random finite points p of the WHOLE surface
//   (0 = all of them, the golden `_det` variant); gamma 30, 100 basis distances
//   linspace(0, 1) m, dim 50 (the basis Gram's numerical rank is about 18).
// - Paper: d_p = ||p - p_ref|| for the points of the keypoint's region (pixel window and
//   search radius, see cloud_kdes_base.h), p_ref the surface centroid unless set.
// The kernel is tabulated over distances (core/size_kernel_table.h, cubic binning,
// error about 1e-7 per component), not evaluated 1600 x 100 times per keypoint.
#include <Eigen/Core>
#include <memory>
#include <optional>

#include "kdes/core/kpca.h"
#include "kdes/core/size_kernel_table.h"
#include "kdes/features/cloud_kdes_base.h"
#include "kdes/features/kernel_pca_projected.h"
#include "kdes/features/point_types.h"

namespace kdes {

/** \brief The two definitions of the distances described by SizeKDES (file comment). */
enum class SizeDefinition {
  Package,  ///< every keypoint is a reference point, distances to sampled surface points
  Paper,    ///< distances of the region's points to one reference point of the cloud
};

/** \brief Size kernel descriptor (Bo, Ren, Fox, IROS 2011) of each keypoint of a cloud; see
  * the file comment for the maths and cloud_kdes_base.h for keypoints, regions and NaN.
  * \tparam PointInT input and surface point type (x, y, z)
  * \tparam PointOutT output type; must hold getDimension() floats (default 50)
  */
template <typename PointInT, typename PointOutT = SizeKDESSignature50>
class SizeKDES : public CloudKDESBase<PointInT, PointOutT, pcl::Feature<PointInT, PointOutT>>,
                 public KernelPCAProjected {
 public:
  using Ptr = std::shared_ptr<SizeKDES<PointInT, PointOutT>>;
  using ConstPtr = std::shared_ptr<const SizeKDES<PointInT, PointOutT>>;
  using Base = CloudKDESBase<PointInT, PointOutT, pcl::Feature<PointInT, PointOutT>>;
  using PointCloudOut = typename Base::PointCloudOut;

  /** \brief Package defaults: dimension 50; at most 1600 points (patchsize^2; 0 = all is
    * the golden `_det` variant); search radius 5 cm and min points 1 (Paper definition only).
    */
  SizeKDES() : Base("SizeKDES", 0.05, 1600, 1), KernelPCAProjected(50) {}  // package: kdesdim 50

  /** \brief Which distances are described.
    * \param[in] d SizeDefinition::Package (default) or SizeDefinition::Paper
    */
  void setDefinition(SizeDefinition d) { definition_ = d; }
  /** \brief Which distances are described. */
  SizeDefinition getDefinition() const { return definition_; }
  /** \brief Paper definition: the reference point p_ref.
    * \param[in] p reference point in the cloud's frame, metres
    */
  void setReferencePoint(const Eigen::Vector3f& p) { reference_ = p; }
  /** \brief Paper definition: use the centroid of the surface's finite points (default). */
  void useCentroidReference() { reference_.reset(); }
  /** \brief The reference point set by setReferencePoint; empty for the centroid. */
  const std::optional<Eigen::Vector3f>& getReferencePoint() const { return reference_; }

  /** \brief Width of the distance kernel.
    * \param[in] g gamma in 1/m^2 (package 30)
    */
  void setGamma(double g) { gamma_ = g; }
  /** \brief Width of the distance kernel (1/m^2). */
  double getGamma() const { return gamma_; }
  /** \brief Basis distances u_j: n values evenly spaced in [lo, hi] metres (package 100 in [0, 1]).
    * \param[in] lo first basis distance
    * \param[in] hi last basis distance
    * \param[in] n number of basis distances
    */
  void setBasis(double lo, double hi, int n) { basis_lo_ = lo, basis_hi_ = hi, basis_n_ = n; }
  /** \brief The basis set by setBasis.
    * \param[out] lo first basis distance
    * \param[out] hi last basis distance
    * \param[out] n number of basis distances
    */
  void getBasis(double& lo, double& hi, int& n) const { lo = basis_lo_, hi = basis_hi_, n = basis_n_; }
  /** \brief Step of the kernel table.
    * \param[in] h step in metres (default 2.5 mm); 0 evaluates the kernel exactly (slow, tests)
    */
  void setTableStep(double h) { table_step_ = h; }
  /** \brief Step of the kernel table in metres (0 = exact kernel). */
  double getTableStep() const { return table_step_; }

  /** \brief The projection compute() uses with the current parameters (set, or learned once and cached). */
  std::shared_ptr<const core::KernelPCAProjection> projection() const;
  /** \brief The basis distances u_j (metres). */
  Eigen::VectorXd basis() const;

 protected:
  bool checkParameters() override;
  bool needsNeighbours() const override { return definition_ == SizeDefinition::Paper; }
  /** \brief Describes every keypoint (called by compute() after initCompute()). */
  void computeFeature(PointCloudOut& output) override;

 private:
  using Base::max_points_;
  using Base::min_points_;
  std::shared_ptr<const core::SizeKernelTable> table(const std::shared_ptr<const core::KernelPCAProjection>& E);

  SizeDefinition definition_ = SizeDefinition::Package;
  std::optional<Eigen::Vector3f> reference_;
  double gamma_ = 30.0;  // package: kparam 30
  double basis_lo_ = 0.0, basis_hi_ = 1.0;
  int basis_n_ = 100;  // package: linspace(0, 1, 100)
  double table_step_ = 0.0025;
  std::string table_key_;
  std::shared_ptr<const core::SizeKernelTable> table_;
};

}  // namespace kdes

#ifdef PCL_NO_PRECOMPILE
#include "kdes/features/impl/size_kdes.hpp"
#endif
