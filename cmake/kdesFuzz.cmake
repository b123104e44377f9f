# libFuzzer harnesses (test/fuzz), included by the top-level CMakeLists with
# -DKDES_BUILD_FUZZ=ON. Needs clang for the whole project, in its own build folder:
#   cmake -S . -B build-fuzz -DKDES_BUILD_FUZZ=ON -DKDES_SANITIZE=ON \
#         -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#         -DKDES_BUILD_TESTS=OFF -DKDES_BUILD_BENCH=OFF -DKDES_BUILD_APPS=OFF
#   cmake --build build-fuzz --target kdes_fuzz && ctest --test-dir build-fuzz -L fuzz
# Each harness is a ctest test (label "fuzz") running for KDES_FUZZ_SECONDS on a copy of
# its seed corpus (test/fuzz/corpus/<harness>/); new inputs go to the build folder,
# crashes to <build>/fuzz/artifacts/. These tests exist only in the fuzz build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "KDES_BUILD_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
set(KDES_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz ctest target runs")
enable_testing()

# Coverage instrumentation for the library code the harnesses reach.
foreach(layer ${KDES_LAYERS})
  if(TARGET kdes_${layer})
    target_compile_options(kdes_${layer} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endforeach()

add_custom_target(kdes_fuzz)
set(_fuzz_dir ${PROJECT_SOURCE_DIR}/test/fuzz)

# kdes_add_fuzzer(<name> SOURCES <files...> LAYERS <layers...> [LIBS <targets...>])
function(kdes_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LAYERS;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  kdes_link_layers(${name} ${F_LAYERS})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  kdes_target_warnings(${name})
  add_dependencies(kdes_fuzz ${name})
  set(work ${PROJECT_BINARY_DIR}/fuzz/${name})
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:halt_on_error=1
            LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/test/sanitizers/lsan.supp
            UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
            $<TARGET_FILE:${name}> -max_total_time=${KDES_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -print_final_stats=1 -artifact_prefix=${PROJECT_BINARY_DIR}/fuzz/artifacts/${name}-
            ${work} ${_fuzz_dir}/corpus/${name})
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 600
    FIXTURES_REQUIRED kdes_fuzz_dirs)
  file(MAKE_DIRECTORY ${work} ${PROJECT_BINARY_DIR}/fuzz/artifacts ${_fuzz_dir}/corpus/${name})
endfunction()
add_test(NAME kdes_fuzz_dirs COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/fuzz/artifacts)
set_tests_properties(kdes_fuzz_dirs PROPERTIES FIXTURES_SETUP kdes_fuzz_dirs LABELS fuzz)

kdes_add_fuzzer(fuzz_png SOURCES ${_fuzz_dir}/fuzz_png.cpp LAYERS frames)
kdes_add_fuzzer(fuzz_location SOURCES ${_fuzz_dir}/fuzz_location.cpp LAYERS frames)
kdes_add_fuzzer(fuzz_frame_name SOURCES ${_fuzz_dir}/fuzz_frame_name.cpp LAYERS frames)
kdes_add_fuzzer(fuzz_model_archive SOURCES ${_fuzz_dir}/fuzz_model_archive.cpp LAYERS io)
# The config and feature-store parsers live in the pipeline layer, which links every
# other layer; they are compiled into their harnesses from their own sources instead
# (they need only io, header-only parameter structs and OpenCV core for their types).
kdes_add_fuzzer(fuzz_config SOURCES ${_fuzz_dir}/fuzz_config.cpp ${PROJECT_SOURCE_DIR}/src/pipeline/config.cpp
  ${PROJECT_SOURCE_DIR}/src/pipeline/descriptor_set.cpp LAYERS io LIBS kdes_ext::pcl Eigen3::Eigen opencv_core)
kdes_add_fuzzer(fuzz_yaml_config SOURCES ${_fuzz_dir}/fuzz_yaml_config.cpp ${PROJECT_SOURCE_DIR}/src/pipeline/config.cpp
  ${PROJECT_SOURCE_DIR}/src/pipeline/descriptor_set.cpp LAYERS io LIBS kdes_ext::pcl Eigen3::Eigen opencv_core)
kdes_add_fuzzer(fuzz_feature_store SOURCES ${_fuzz_dir}/fuzz_feature_store.cpp
  ${PROJECT_SOURCE_DIR}/src/pipeline/feature_store.cpp LAYERS frames io LIBS Eigen3::Eigen)
