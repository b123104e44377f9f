# The whole-process benchmark (bench/whole_process.py): kdes_extract as a user runs it,
# against the PCL peer below in the same run. The peer is OpenCV + PCL only, no libkdes.
add_executable(bench_pcl_peer ${CMAKE_CURRENT_SOURCE_DIR}/pcl_peer.cpp)
target_include_directories(bench_pcl_peer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(bench_pcl_peer PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(bench_pcl_peer PRIVATE pcl_features pcl_search pcl_kdtree pcl_common opencv_imgcodecs
  opencv_core OpenMP::OpenMP_CXX)
kdes_target_warnings(bench_pcl_peer)
