# The dependencies of kdes's public headers (Eigen, OpenMP, OpenCV core, PCL with FLANN,
# nlohmann_json): included by the build (kdesDependencies.cmake) and by the installed
# kdesConfig.cmake, so a consumer's find_package(kdes) needs only these.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(OpenCV 4 REQUIRED COMPONENTS core)
find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree search features)
find_package(nlohmann_json 3 REQUIRED)

if(NOT TARGET kdes_ext::pcl)
  add_library(kdes_ext::pcl INTERFACE IMPORTED)
  # PCL headers are system headers: their warnings are not ours.
  set_target_properties(kdes_ext::pcl PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${PCL_INCLUDE_DIRS}"
    INTERFACE_INCLUDE_DIRECTORIES "${PCL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "pcl_common;pcl_io;pcl_kdtree;pcl_search;pcl_features;FLANN::FLANN"
    INTERFACE_COMPILE_OPTIONS "${PCL_DEFINITIONS}")
endif()
