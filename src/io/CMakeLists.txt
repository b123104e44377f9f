# Every .cpp of this folder belongs to the layer (new files need no edit here).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
kdes_add_layer(io
  SOURCES ${sources}
  DEPENDS kdes_ext::hdf5 kdes_ext::yaml kdes_ext::xxhash nlohmann_json::nlohmann_json)
