# libkdes_pcd.so: a module (dlopen-ed by libkdes on the first .pcd file) holding the one
# call into PCL's io library, so that libkdes and the apps do not load libpcl_io and VTK
# at start-up. Built next to libkdes.so (where src/eval/pcd_reader.cpp looks for it first)
# and installed beside it.
add_library(kdes_pcd MODULE ${CMAKE_CURRENT_SOURCE_DIR}/pcd_reader_module.cpp)
target_include_directories(kdes_pcd SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(kdes_pcd PRIVATE pcl_io pcl_common)
target_compile_definitions(kdes_pcd PRIVATE ${PCL_DEFINITIONS})
set_target_properties(kdes_pcd PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/..
  CXX_VISIBILITY_PRESET hidden)
kdes_target_warnings(kdes_pcd)
