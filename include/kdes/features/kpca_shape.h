#pragma once
// KPCAShape: the kernel PCA shape feature of Bo, Ren, Fox, "Depth Kernel Descriptors for
// Object Recognition" (IROS 2011; in the paper, not in the reference package), as a
// pcl::Feature.
//
// For a keypoint, take the points of its region (within 4 cm; inside the pixel window on
// an organized surface, see cloud_kdes_base.h), at most 200 of them (seeded sample), and
// form the local kernel matrix K[s, t] = exp(-gamma_k ||s - t||^2). The descriptor is its
// top L = 50 eigenvalues, sorted descending, zero padded when there are fewer points; by
// default the eigenvalues of K / n (the kernel-PCA covariance spectrum: its sum is 1 and it
// does not grow with the sample size), the raw eigenvalues of K as an option. It does not
// change under rotation or translation of the cloud. gamma_k was chosen by validation on
// the shared sample (docs/cloud_descriptors.md). The eigenvalues come from a small exact
// Taylor feature expansion when that is accurate to 1e-6, else from the n x n matrix
// (core/local_kpca.h).
#include <memory>

#include "kdes/core/local_kpca.h"
#include "kdes/features/cloud_kdes_base.h"
#include "kdes/features/point_types.h"

namespace kdes {

/** \brief Kernel PCA shape feature (Bo, Ren, Fox, IROS 2011) of each keypoint of a cloud;
  * see the file comment for the maths and cloud_kdes_base.h for keypoints, regions and NaN.
  * \tparam PointInT input and surface point type (x, y, z)
  * \tparam PointOutT output type; must hold getDimension() floats (default 50)
  */
template <typename PointInT, typename PointOutT = KPCAShapeSignature50>
class KPCAShape : public CloudKDESBase<PointInT, PointOutT, pcl::Feature<PointInT, PointOutT>> {
 public:
  using Ptr = std::shared_ptr<KPCAShape<PointInT, PointOutT>>;
  using ConstPtr = std::shared_ptr<const KPCAShape<PointInT, PointOutT>>;
  using Base = CloudKDESBase<PointInT, PointOutT, pcl::Feature<PointInT, PointOutT>>;
  using PointCloudOut = typename Base::PointCloudOut;

  /// Default gamma_k, 1/m^2, chosen by validation (docs/cloud_descriptors.md).
  static constexpr double kDefaultGamma = 30.0;

  /** \brief Paper defaults: search radius 4 cm, at most 200 points; regions of fewer than 5 give NaN. */
  KPCAShape() : Base("KPCAShape", 0.04, 200, 5) {}

  /** \brief Width of the local kernel.
    * \param[in] g gamma_k in 1/m^2 (default kDefaultGamma)
    */
  void setGamma(double g) { gamma_ = g; }
  /** \brief Width of the local kernel (1/m^2). */
  double getGamma() const { return gamma_; }
  /** \brief Number of eigenvalues L.
    * \param[in] dim must equal PointOutT's size (checked in initCompute; default 50)
    */
  void setDimension(int dim) { options_.num_eigenvalues = dim; }
  /** \brief Number of eigenvalues L. */
  int getDimension() const { return options_.num_eigenvalues; }
  /** \brief Which matrix's eigenvalues are returned.
    * \param[in] on true (default): of K / n; false: of K (the paper's wording)
    */
  void setDivideByCount(bool on) { options_.divide_by_count = on; }
  /** \brief Whether the eigenvalues are those of K / n. */
  bool getDivideByCount() const { return options_.divide_by_count; }
  /** \brief Accuracy of the fast path; the exact solver runs when it cannot be met.
    * \param[in] t maximum entrywise error of K
    */
  void setTolerance(double t) { options_.tolerance = t; }
  /** \brief Accuracy of the fast path (maximum entrywise error of K). */
  double getTolerance() const { return options_.tolerance; }
  /** \brief Highest degree of the Taylor feature expansion of the fast path.
    * \param[in] d degree; -1 disables the fast path (exact n x n eigenvalues always)
    */
  void setMaxSeriesDegree(int d) { options_.max_degree = d; }
  /** \brief Highest degree of the fast path (-1: disabled). */
  int getMaxSeriesDegree() const { return options_.max_degree; }

 protected:
  bool checkParameters() override;
  /** \brief Describes every keypoint (called by compute() after initCompute()). */
  void computeFeature(PointCloudOut& output) override;

 private:
  double gamma_ = kDefaultGamma;
  using Base::max_points_;
  using Base::min_points_;
  core::LocalKpcaOptions options_;
};

}  // namespace kdes

#ifdef PCL_NO_PRECOMPILE
#include "kdes/features/impl/kpca_shape.hpp"
#endif
