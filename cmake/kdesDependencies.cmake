# Finds every dependency of the kdes library (for the build). The part a consumer needs
# (what the public headers include: Eigen, OpenMP, OpenCV core, PCL, nlohmann_json) is
# in kdesPublicDependencies.cmake, which the installed kdesConfig.cmake includes alone:
# libsvm, liblinear, HDF5, libyaml and OpenBLAS are private to libkdes.so.
include(${CMAKE_CURRENT_LIST_DIR}/kdesPublicDependencies.cmake)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
# libpng decodes the frames (frames/png_codec); imgcodecs only in synth, tests and benchmarks.
find_package(PNG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)

# kdes_import_c_library(<target> <VAR> HEADER <file> NAMES <names...> [LINK <libs...>])
# An imported target for a C library that ships without a CMake config on Debian: finds
# <file> (cache KDES_<VAR>_INCLUDE_DIR) and the library (KDES_<VAR>_LIBRARY).
function(kdes_import_c_library target var)
  cmake_parse_arguments(A "" "HEADER" "NAMES;LINK" ${ARGN})
  if(TARGET ${target})
    return()
  endif()
  find_path(KDES_${var}_INCLUDE_DIR ${A_HEADER} REQUIRED)
  find_library(KDES_${var}_LIBRARY NAMES ${A_NAMES} REQUIRED)
  add_library(${target} UNKNOWN IMPORTED)
  set_target_properties(${target} PROPERTIES IMPORTED_LOCATION "${KDES_${var}_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${KDES_${var}_INCLUDE_DIR}" INTERFACE_LINK_LIBRARIES "${A_LINK}")
endfunction()

find_library(KDES_BLAS_LIBRARY NAMES openblas blas REQUIRED)
kdes_import_c_library(kdes_ext::svm LIBSVM HEADER libsvm/svm.h NAMES svm)
kdes_import_c_library(kdes_ext::linear LIBLINEAR HEADER linear.h NAMES linear LINK ${KDES_BLAS_LIBRARY})
kdes_import_c_library(kdes_ext::yaml YAML HEADER yaml.h NAMES yaml)  # YAML config files
# xxHash (XXH3: the checksum of model and store files, format version 2).
kdes_import_c_library(kdes_ext::xxhash XXHASH HEADER xxhash.h NAMES xxhash)
if(NOT TARGET kdes_ext::hdf5)
  add_library(kdes_ext::hdf5 INTERFACE IMPORTED)
  set_target_properties(kdes_ext::hdf5 PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${HDF5_INCLUDE_DIRS}"
    INTERFACE_INCLUDE_DIRECTORIES "${HDF5_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${HDF5_LIBRARIES}"
    INTERFACE_COMPILE_OPTIONS "${HDF5_DEFINITIONS}")
endif()
# OpenBLAS (runtime-dispatching kernels, safe for the non-AVX PCL build) with its cblas.h.
if(NOT TARGET kdes_ext::blas)
  find_library(KDES_OPENBLAS_LIBRARY NAMES openblas REQUIRED)
  find_path(KDES_CBLAS_INCLUDE_DIR cblas.h PATHS /usr/include/x86_64-linux-gnu/openblas-pthread
            /usr/include/openblas PATH_SUFFIXES openblas-pthread REQUIRED)
  add_library(kdes_ext::blas INTERFACE IMPORTED)
  set_target_properties(kdes_ext::blas PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${KDES_CBLAS_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${KDES_OPENBLAS_LIBRARY}")
endif()
