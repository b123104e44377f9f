// Explicit instantiations of DepthNormalEstimation over PCL's point types with x, y, z and
// the normal types, as PCL's own src/normal_3d.cpp does. For other types include
// impl/depth_normals.hpp (or define PCL_NO_PRECOMPILE before depth_normals.h).
#include "kdes/features/impl/depth_normals.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#ifdef PCL_ONLY_CORE_POINT_TYPES
PCL_INSTANTIATE_PRODUCT(DepthNormalEstimation, ((pcl::PointXYZ)(pcl::PointXYZRGB)(pcl::PointXYZRGBA))((pcl::Normal)(pcl::PointNormal)))
#else
PCL_INSTANTIATE_PRODUCT(DepthNormalEstimation, (PCL_XYZ_POINT_TYPES)(PCL_NORMAL_POINT_TYPES))
#endif
