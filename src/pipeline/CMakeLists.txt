# Every .cpp of this folder belongs to the layer (new files need no edit here).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
kdes_add_layer(pipeline SOURCES ${sources} DEPENDS kdes_core kdes_frames kdes_io kdes_geometry kdes_image kdes_features kdes_covariance kdes_pooling kdes_learning kdes_ext::hdf5 nlohmann_json::nlohmann_json)
