#include "kdes/features/covariance_descriptor.h"

#include <limits>

#include "kdes/frames/rgbd_frame.h"

namespace kdes {

CovarianceDescriptorResult computeCovarianceDescriptorDetailed(
    const frames::RGBDFrame& frame, const CovarianceFeatureSet& set,
    const CovarianceDescriptorOptions& options) {
  CovarianceDescriptorResult res;
  const int d = set.dimension();
  res.descriptor =
      Eigen::VectorXf::Constant(covarianceVectorSize(d), std::numeric_limits<float>::quiet_NaN());
  pcl::PointCloud<CovariancePointFeatures> cloud;
  const CovariancePointFeatureInfo info =
      computeCovariancePointFeatures(frame, set, cloud, options.features, options.intrinsics);
  res.object_pixels = info.object_pixels;
  res.sampled_points = static_cast<int>(cloud.size());
  if (!info.failure_reason.empty()) {
    res.failure_reason = info.failure_reason;
    return res;
  }
  const std::vector<int>& cols = set.indices();
  Eigen::MatrixXf f(static_cast<Eigen::Index>(cloud.size()), d);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    for (int j = 0; j < d; ++j)
      f(static_cast<Eigen::Index>(i), j) =
          cloud.points[i].values[cols[static_cast<std::size_t>(j)]];
  LogCovarianceResult r = logCovarianceDescriptor(f, options.matrix);
  res.valid_points = r.num_points;
  res.failure_reason = r.failure_reason;
  res.descriptor = std::move(r.descriptor);
  res.covariance = std::move(r.covariance);
  return res;
}

Eigen::VectorXf computeCovarianceDescriptor(const frames::RGBDFrame& frame, const std::string& codes,
                                            const CovarianceDescriptorOptions& options,
                                            std::string* failure_reason) {
  CovarianceDescriptorResult r =
      computeCovarianceDescriptorDetailed(frame, CovarianceFeatureSet::parse(codes), options);
  if (failure_reason) *failure_reason = r.failure_reason;
  return std::move(r.descriptor);
}

}  // namespace kdes
