# Two object libraries share this folder: the kernel-descriptor features and the
# covariance descriptor (covariance*.cpp), so each rebuilds and links on its own.
file(GLOB all_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB cov_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/covariance*.cpp)
if(cov_sources)
  list(REMOVE_ITEM all_sources ${cov_sources})
endif()
kdes_add_layer(features SOURCES ${all_sources} DEPENDS kdes_core kdes_geometry kdes_ext::pcl Eigen3::Eigen)
kdes_add_layer(covariance SOURCES ${cov_sources}
  DEPENDS kdes_geometry kdes_frames kdes_ext::pcl Eigen3::Eigen opencv_core opencv_imgproc)
# Point types instantiated in libkdes: PCL's core ones by default (PointXYZ, XYZRGB, XYZRGBA,
# PointNormal, XYZRGBNormal; Normal and PointNormal for normals), as PCL's own
# PCL_ONLY_CORE_POINT_TYPES does. OFF instantiates every type of PCL_XYZ_POINT_TYPES x
# PCL_NORMAL_POINT_TYPES (about 108 SpinKDES classes: each of spin_kdes.cpp and
# depth_normals.cpp then takes minutes to compile). Other types work without it through the
# impl/*.hpp headers (PCL_NO_PRECOMPILE).
option(KDES_ONLY_CORE_POINT_TYPES "Instantiate the cloud descriptors for PCL's core point types only" ON)
if(KDES_ONLY_CORE_POINT_TYPES)
  target_compile_definitions(kdes_features PRIVATE PCL_ONLY_CORE_POINT_TYPES)
endif()
