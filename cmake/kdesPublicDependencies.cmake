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
  # PCL headers are system headers: their warnings are not ours. Linked: the PCL libraries
  # whose code libkdes calls. Not pcl_features (the three estimators kdes runs are compiled
  # from PCL's templates: features/covariance_pcl_estimators.cpp) nor pcl_io (the PCD reader
  # is a module loaded on first use: src/pcd_reader/): each costs tens of milliseconds of
  # dynamic linking at every start of every program. A consumer that uses them links them.
  set_target_properties(kdes_ext::pcl PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${PCL_INCLUDE_DIRS}"
    INTERFACE_INCLUDE_DIRECTORIES "${PCL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "pcl_common;pcl_kdtree;pcl_search;FLANN::FLANN"
    INTERFACE_COMPILE_OPTIONS "${PCL_DEFINITIONS}")
endif()
