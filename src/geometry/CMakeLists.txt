file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
kdes_add_layer(geometry SOURCES ${sources} DEPENDS kdes_frames kdes_ext::pcl Eigen3::Eigen opencv_core)
