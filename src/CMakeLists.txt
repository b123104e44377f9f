# Layers in dependency order (ARCHITECTURE.md). Each folder declares its sources with
# kdes_add_layer(); a folder without sources yet is skipped.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in ${PROJECT_BINARY_DIR}/include/kdes/version.h @ONLY)

foreach(layer core frames io geometry image features pooling learning pipeline eval synth)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()

add_subdirectory(pcd_reader)

add_library(kdes SHARED)
add_library(kdes::kdes ALIAS kdes)
set_target_properties(kdes PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME kdes)
# The external libraries of every layer are kdes's: PUBLIC for those the installed
# headers include (a consumer needs their headers and flags), PRIVATE for the rest
# (libsvm, liblinear, HDF5, libyaml, OpenBLAS, OpenCV imgproc/imgcodecs: only
# libkdes.so links them, a consumer needs none of their dev packages).
set(kdes_public_deps Eigen3::Eigen OpenMP::OpenMP_CXX opencv_core kdes_ext::pcl nlohmann_json::nlohmann_json)
foreach(layer ${KDES_LAYERS})
  target_sources(kdes PRIVATE $<TARGET_OBJECTS:kdes_${layer}>)
  get_target_property(deps kdes_${layer} INTERFACE_LINK_LIBRARIES)
  foreach(d ${deps})
    if(NOT d MATCHES "^kdes_[a-z]+$")
      if(d IN_LIST kdes_public_deps)
        target_link_libraries(kdes PUBLIC ${d})
      else()
        target_link_libraries(kdes PRIVATE ${d})
      endif()
    endif()
  endforeach()
endforeach()
target_link_libraries(kdes PRIVATE ${CMAKE_DL_LIBS})  # dlopen of the PCD module
add_dependencies(kdes kdes_pcd)
target_compile_features(kdes PUBLIC cxx_std_17)
target_include_directories(kdes PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# The synthetic turntable renderer is test data, not recognition: its own library
# (libkdes_synth.so, kdes::synth) on top of libkdes, used by the tests, the demo's
# kdes_synth and anyone who wants synthetic frames; libkdes does not contain it.
add_library(kdes_synth_lib SHARED $<TARGET_OBJECTS:kdes_synth>)
add_library(kdes::synth ALIAS kdes_synth_lib)
set_target_properties(kdes_synth_lib PROPERTIES OUTPUT_NAME kdes_synth VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME synth)
target_link_libraries(kdes_synth_lib PUBLIC kdes PRIVATE opencv_imgproc opencv_imgcodecs)
