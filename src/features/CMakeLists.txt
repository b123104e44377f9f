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
