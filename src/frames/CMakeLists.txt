# Every .cpp of this folder belongs to the layer (new files need no edit here).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
kdes_add_layer(frames SOURCES ${sources} DEPENDS opencv_core opencv_imgproc PNG::PNG)
