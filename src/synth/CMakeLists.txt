# Every .cpp of this folder belongs to the layer (new files need no edit here).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
kdes_add_layer(synth STANDALONE SOURCES ${sources} DEPENDS kdes_core kdes_frames kdes_geometry opencv_core opencv_imgproc opencv_imgcodecs Eigen3::Eigen)
