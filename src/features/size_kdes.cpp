// Explicit instantiations of SizeKDES over PCL's point types with x, y, z, as PCL's own
// src/fpfh.cpp does. For another input type include impl/size_kdes.hpp (or define
// PCL_NO_PRECOMPILE before size_kdes.h).
#include "kdes/features/impl/size_kdes.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#ifdef PCL_ONLY_CORE_POINT_TYPES
PCL_INSTANTIATE_PRODUCT(SizeKDES, ((pcl::PointXYZ)(pcl::PointXYZRGB)(pcl::PointXYZRGBA))((kdes::SizeKDESSignature50)))
#else
PCL_INSTANTIATE_PRODUCT(SizeKDES, (PCL_XYZ_POINT_TYPES)((kdes::SizeKDESSignature50)))
#endif
