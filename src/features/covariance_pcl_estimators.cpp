// PCL's NormalEstimation, NormalEstimationOMP and PrincipalCurvaturesEstimation for the
// one point type kdes runs them on (pcl::PointXYZRGB with pcl::Normal: the covariance
// features and the `pcl` normal method), compiled here from PCL's own template
// definitions, as PCL does for custom point types (PCL_NO_PRECOMPILE). In the covariance
// layer, their main user (pipeline's `pcl` normal method is the other).
//
// Why: these five functions were libkdes's only use of libpcl_features, and loading that
// library costs about 100,000 symbol relocations at every start of every kdes program
// (about 75 ms of a 100 ms start-up budget, BENCHMARKS.md "Whole process"). The code is
// PCL's, unchanged; a program that also links libpcl_features gets the same definitions.
#include <pcl/features/impl/normal_3d.hpp>
#include <pcl/features/impl/normal_3d_omp.hpp>
#include <pcl/features/impl/principal_curvatures.hpp>
#include <pcl/point_types.h>

template class pcl::NormalEstimation<pcl::PointXYZRGB, pcl::Normal>;
template class pcl::NormalEstimationOMP<pcl::PointXYZRGB, pcl::Normal>;
template class pcl::PrincipalCurvaturesEstimation<pcl::PointXYZRGB, pcl::Normal, pcl::PrincipalCurvatures>;
