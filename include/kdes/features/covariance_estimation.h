#pragma once
// CovarianceEstimation: the covariance descriptor of one object (Fehr, Beksi, Zermas,
// Papanikolopoulos, "RGB-D Object Classification Using Covariance Descriptors", ICRA
// 2014), as a PCL global feature (the VFH/ESF shape: ONE output point per object).
//
// Input: a cloud of per-point features (PointInT with a float array `values` holding the
// 22 features in the kdes order, i.e. kdes::CovariancePointFeatures, produced from an
// RGB-D crop by computeCovariancePointFeatures, covariance_features.h); indices_ select
// the object's points (default: all). The feature set (setFeatureSet, default all 22)
// picks d of the 22 values. Points with any non-finite selected value are dropped.
//
// Output: one PointOutT holding the vectorised log-covariance of the d features
// (covariance_matrix.h): covariance in double, symmetrised, ridge eps = 1e-6 trace/d
// (regularisation options), matrix log by symmetric eigen-decomposition, upper triangle
// with off-diagonals times sqrt(2), so the Euclidean distance between two outputs is the
// log-Euclidean distance ||log A - log B||_F. PointOutT must hold exactly d(d+1)/2 floats
// in `values` (CovarianceSignature6 ... CovarianceSignature253); this is checked at
// compute time (PCL_ERROR naming the class, empty output).
// Fewer than max(min_points = 32, d + 1) valid points: the output point is all NaN,
// output.is_dense = false, and getFailureReason() says why.
//
// Example:
//   pcl::PointCloud<kdes::CovariancePointFeatures>::Ptr feats(new ...);
//   kdes::computeCovariancePointFeatures(frame, kdes::CovarianceFeatureSet::all(), *feats);
//   kdes::CovarianceEstimation<kdes::CovariancePointFeatures, kdes::CovarianceSignature253> est;
//   est.setInputCloud(feats);
//   pcl::PointCloud<kdes::CovarianceSignature253> out;
//   est.compute(out);  // out.size() == 1
//
// Instantiated in the library for CovariancePointFeatures and every registered
// CovarianceSignature<M>; for other PointInT include impl/covariance_estimation.hpp
// with PCL_NO_PRECOMPILE defined.
#include <pcl/features/feature.h>

#include <Eigen/Core>
#include <string>

#include "kdes/features/covariance_features.h"
#include "kdes/features/covariance_matrix.h"
#include "kdes/features/covariance_point_types.h"

namespace kdes {

/** \brief Covariance descriptor of one object (Fehr et al., ICRA 2014): one output point
  * holding the vectorised log-covariance of the selected per-point features (file comment).
  * \tparam PointInT per-point features with a float array `values` (CovariancePointFeatures)
  * \tparam PointOutT output with exactly d(d+1)/2 floats in `values` (CovarianceSignatureM)
  */
template <typename PointInT, typename PointOutT>
class CovarianceEstimation : public pcl::Feature<PointInT, PointOutT> {
 public:
  using Ptr = pcl::shared_ptr<CovarianceEstimation<PointInT, PointOutT>>;
  using ConstPtr = pcl::shared_ptr<const CovarianceEstimation<PointInT, PointOutT>>;
  using pcl::Feature<PointInT, PointOutT>::feature_name_;
  using pcl::Feature<PointInT, PointOutT>::getClassName;
  using pcl::Feature<PointInT, PointOutT>::indices_;
  using pcl::Feature<PointInT, PointOutT>::input_;
  using PointCloudOut = typename pcl::Feature<PointInT, PointOutT>::PointCloudOut;

  /** \brief Feature set: all 22; ridge 1e-6 trace/d; >= 32 points; all threads. (Constructor
    * and destructor are out of line so code using the stock instantiations needs no PCL impl.)
    */
  CovarianceEstimation();
  ~CovarianceEstimation() override;

  /** \brief Which of the 22 features enter the covariance.
    * \param[in] set the feature set (d = set.dimension())
    */
  void setFeatureSet(const CovarianceFeatureSet& set) { feature_set_ = set; }
  /** \brief Which of the 22 features enter the covariance, from a code string.
    * \param[in] codes e.g. "PCN", "PCIMIDNKk"; std::invalid_argument on a bad letter
    */
  void setFeatureSet(const std::string& codes) {
    feature_set_ = CovarianceFeatureSet::parse(codes);
  }
  /** \brief The feature set. */
  const CovarianceFeatureSet& getFeatureSet() const { return feature_set_; }

  /** \brief Ridge and minimum point count.
    * \param[in] options see covariance_matrix.h
    */
  void setMatrixOptions(const CovarianceMatrixOptions& options) { matrix_options_ = options; }
  /** \brief Ridge and minimum point count. */
  const CovarianceMatrixOptions& getMatrixOptions() const { return matrix_options_; }

  /** \brief Threads used to gather the feature rows; the result does not depend on it.
    * \param[in] nr_threads number of threads, 0 = all cores (default)
    */
  void setNumberOfThreads(unsigned int nr_threads = 0) { threads_ = nr_threads; }
  /** \brief Threads used to gather the feature rows (0 = all cores). */
  unsigned int getNumberOfThreads() const { return threads_; }

  /** \brief Computes the single output point (file comment). Hides pcl::Feature::compute
    * (as pcl::VFHEstimation does): the output has one point, not one per index.
    * \param[out] output one point; empty when initCompute fails
    */
  void compute(PointCloudOut& output);

  /** \brief Raw covariance (d x d, before the ridge) of the last successful compute(); empty otherwise. */
  const Eigen::MatrixXd& getCovarianceMatrix() const { return covariance_; }
  /** \brief Number of points that had every selected feature finite in the last compute(). */
  int getNumberOfValidPoints() const { return num_valid_points_; }
  /** \brief Why the last compute() produced NaN or an empty output; empty after success. */
  const std::string& getFailureReason() const { return failure_reason_; }

 protected:
  /** \brief PCLBase::initCompute() (input and indices), then the feature set against PointOutT.
    * Not pcl::Feature::initCompute(): the descriptor has no neighbourhood, so that call would
    * demand a radius or k for nothing and build a k-d tree over the object's x, y, z on
    * every compute(); the surface (setSearchSurface) and search method are not used.
    */
  bool initCompute() override;
  /** \brief Fills output[0] (called by compute() after initCompute()). */
  void computeFeature(PointCloudOut& output) override;

 private:
  CovarianceFeatureSet feature_set_;
  CovarianceMatrixOptions matrix_options_;
  unsigned int threads_ = 0;
  Eigen::MatrixXd covariance_;
  int num_valid_points_ = 0;
  std::string failure_reason_;
};

#ifndef PCL_NO_PRECOMPILE
// Instantiated in the library (src/features/covariance_estimation.cpp).
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature6>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature21>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature28>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature45>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature55>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature78>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature91>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature136>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature190>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature210>;
extern template class CovarianceEstimation<CovariancePointFeatures, CovarianceSignature253>;
#endif

}  // namespace kdes

#ifdef PCL_NO_PRECOMPILE
#include "kdes/features/impl/covariance_estimation.hpp"
#endif
