// Explicit instantiations of KPCAShape over PCL's point types with x, y, z, as PCL's own
// src/fpfh.cpp does. For another input type include impl/kpca_shape.hpp (or define
// PCL_NO_PRECOMPILE before kpca_shape.h).
#include "kdes/features/impl/kpca_shape.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#ifdef PCL_ONLY_CORE_POINT_TYPES
PCL_INSTANTIATE_PRODUCT(KPCAShape, ((pcl::PointXYZ)(pcl::PointXYZRGB)(pcl::PointXYZRGBA))((kdes::KPCAShapeSignature50)))
#else
PCL_INSTANTIATE_PRODUCT(KPCAShape, (PCL_XYZ_POINT_TYPES)((kdes::KPCAShapeSignature50)))
#endif
