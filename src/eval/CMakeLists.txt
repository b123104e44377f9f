# Every .cpp of this folder belongs to the layer (new files need no edit here).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
kdes_add_layer(eval SOURCES ${sources} DEPENDS kdes_core kdes_frames kdes_io kdes_pipeline opencv_core opencv_imgproc
  nlohmann_json::nlohmann_json Eigen3::Eigen)
