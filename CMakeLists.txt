cmake_minimum_required(VERSION 3.16)
# C is required: PCL's CMake config loads VTK, whose VTK::mpi target links MPI::MPI_C,
# which FindMPI defines only when C is enabled; FindHDF5's C component compiles C too.
project(kdes VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KDES_BUILD_TESTS "Build the GoogleTest suites" ON)
option(KDES_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(KDES_BUILD_APPS "Build the command-line apps" ON)
option(KDES_WERROR "Treat warnings as errors" OFF)
option(KDES_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(KDES_BUILD_PYTHON "Build the Python module (when pybind11 is found)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
# Installed binaries find libkdes.so relative to themselves ($ORIGIN/../lib), so an
# install into any prefix runs without LD_LIBRARY_PATH (the Python module sets its own).
if(NOT DEFINED CMAKE_INSTALL_RPATH)
  file(RELATIVE_PATH kdes_bin_to_lib "/p/${CMAKE_INSTALL_BINDIR}" "/p/${CMAKE_INSTALL_LIBDIR}")
  set(CMAKE_INSTALL_RPATH "$ORIGIN/${kdes_bin_to_lib}")
endif()
# Record a shared library as needed only if it provides a symbol: every library loaded costs
# start-up time in every program (BENCHMARKS.md, "Whole process").
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_link_options(LINKER:--as-needed)
endif()
include(kdesWarnings)
include(kdesDependencies)
include(kdesLayers)

# Where tests and benchmarks look for the shared real data (skipped when absent).
set(KDES_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding shared data/ and reference/")

add_subdirectory(src)
if(KDES_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(KDES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(KDES_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(KDES_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# libFuzzer harnesses (clang only; test/fuzz), when cmake/kdesFuzz.cmake is present.
option(KDES_BUILD_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
if(KDES_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/kdesFuzz.cmake)
  include(kdesFuzz)
endif()

include(kdesInstall)
