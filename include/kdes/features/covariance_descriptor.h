#pragma once
// One call from an RGB-D crop to its covariance descriptor (Fehr et al., ICRA 2014):
// per-point features (covariance_features.h) -> log-covariance vector
// (covariance_matrix.h). This is what the pipeline calls; CovarianceEstimation
// (covariance_estimation.h) is the same computation as a pcl::Feature.
#include <Eigen/Core>
#include <string>

#include "kdes/features/covariance_features.h"
#include "kdes/features/covariance_matrix.h"
#include "kdes/geometry/intrinsics.h"

namespace kdes::frames {
struct RGBDFrame;
}

namespace kdes {

struct CovarianceDescriptorOptions {
  CovariancePointFeatureOptions
      features;                     ///< radius 2 cm, <= 2000 lattice points, mask, metric units
  CovarianceMatrixOptions matrix;   ///< ridge 1e-6 trace/d, >= max(32, d+1) points
  geometry::Intrinsics intrinsics;  ///< Kinect defaults of the RGB-D Object Dataset
};

struct CovarianceDescriptorResult {
  Eigen::VectorXf descriptor;  ///< d(d+1)/2 values; all NaN on failure
  Eigen::MatrixXd covariance;  ///< raw d x d covariance (before the ridge); empty on failure
  int object_pixels = 0;       ///< pixels with depth in the mask
  int sampled_points = 0;      ///< points on the sampling lattice
  int valid_points = 0;        ///< of those, with every enabled feature finite
  std::string failure_reason;  ///< empty on success
  bool ok() const { return failure_reason.empty(); }
};

/// Descriptor of `frame` for the feature set. Data problems (no colour when C/I/M are
/// asked for, too few valid points) give an all-NaN descriptor and a reason; a malformed
/// frame throws std::invalid_argument.
CovarianceDescriptorResult computeCovarianceDescriptorDetailed(
    const frames::RGBDFrame& frame, const CovarianceFeatureSet& set,
    const CovarianceDescriptorOptions& options = CovarianceDescriptorOptions());

/// Same, from a code string (throws std::invalid_argument for an unknown letter); returns
/// the descriptor and, if `failure_reason` is given, sets it (empty on success).
Eigen::VectorXf computeCovarianceDescriptor(
    const frames::RGBDFrame& frame, const std::string& codes,
    const CovarianceDescriptorOptions& options = CovarianceDescriptorOptions(),
    std::string* failure_reason = nullptr);

}  // namespace kdes
