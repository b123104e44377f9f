// Explicit instantiations of SpinKDES over PCL's point types with x, y, z and with normals,
// as PCL's own src/fpfh.cpp does. For other types include impl/spin_kdes.hpp (or define
// PCL_NO_PRECOMPILE before spin_kdes.h).
#include "kdes/features/impl/spin_kdes.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#ifdef PCL_ONLY_CORE_POINT_TYPES
PCL_INSTANTIATE_PRODUCT(SpinKDES, ((pcl::PointXYZ)(pcl::PointXYZRGB)(pcl::PointXYZRGBA)(pcl::PointNormal)(pcl::PointXYZRGBNormal))((pcl::Normal)(pcl::PointNormal))((kdes::SpinKDESSignature200)))
#else
PCL_INSTANTIATE_PRODUCT(SpinKDES, (PCL_XYZ_POINT_TYPES)(PCL_NORMAL_POINT_TYPES)((kdes::SpinKDESSignature200)))
#endif
