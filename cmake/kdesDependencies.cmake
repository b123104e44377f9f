# Finds every dependency of the kdes library (for the build). The part a consumer needs
# (what the public headers include: Eigen, OpenMP, OpenCV core, PCL, nlohmann_json) is
# in kdesPublicDependencies.cmake, which the installed kdesConfig.cmake includes alone:
# libsvm, liblinear, HDF5, libyaml and OpenBLAS are private to libkdes.so.
include(${CMAKE_CURRENT_LIST_DIR}/kdesPublicDependencies.cmake)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(HDF5 REQUIRED COMPONENTS C CXX)

# libsvm, liblinear and a BLAS ship without CMake configs on Debian.
if(NOT TARGET kdes_ext::svm)
  find_path(KDES_LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
  find_library(KDES_LIBSVM_LIBRARY NAMES svm REQUIRED)
  add_library(kdes_ext::svm UNKNOWN IMPORTED)
  set_target_properties(kdes_ext::svm PROPERTIES IMPORTED_LOCATION "${KDES_LIBSVM_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${KDES_LIBSVM_INCLUDE_DIR}")
endif()
if(NOT TARGET kdes_ext::linear)
  find_path(KDES_LIBLINEAR_INCLUDE_DIR linear.h REQUIRED)
  find_library(KDES_LIBLINEAR_LIBRARY NAMES linear REQUIRED)
  find_library(KDES_BLAS_LIBRARY NAMES openblas blas REQUIRED)
  add_library(kdes_ext::linear UNKNOWN IMPORTED)
  set_target_properties(kdes_ext::linear PROPERTIES IMPORTED_LOCATION "${KDES_LIBLINEAR_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${KDES_LIBLINEAR_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${KDES_BLAS_LIBRARY}")
endif()
if(NOT TARGET kdes_ext::hdf5)
  add_library(kdes_ext::hdf5 INTERFACE IMPORTED)
  set_target_properties(kdes_ext::hdf5 PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${HDF5_INCLUDE_DIRS}"
    INTERFACE_INCLUDE_DIRECTORIES "${HDF5_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${HDF5_LIBRARIES}"
    INTERFACE_COMPILE_OPTIONS "${HDF5_DEFINITIONS}")
endif()
# libyaml (YAML config files; a C library without a CMake config).
if(NOT TARGET kdes_ext::yaml)
  find_path(KDES_YAML_INCLUDE_DIR yaml.h REQUIRED)
  find_library(KDES_YAML_LIBRARY NAMES yaml REQUIRED)
  add_library(kdes_ext::yaml UNKNOWN IMPORTED)
  set_target_properties(kdes_ext::yaml PROPERTIES IMPORTED_LOCATION "${KDES_YAML_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${KDES_YAML_INCLUDE_DIR}")
endif()
# xxHash (XXH3: the checksum of model and store files, format version 2).
if(NOT TARGET kdes_ext::xxhash)
  find_path(KDES_XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
  find_library(KDES_XXHASH_LIBRARY NAMES xxhash REQUIRED)
  add_library(kdes_ext::xxhash UNKNOWN IMPORTED)
  set_target_properties(kdes_ext::xxhash PROPERTIES IMPORTED_LOCATION "${KDES_XXHASH_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${KDES_XXHASH_INCLUDE_DIR}")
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
