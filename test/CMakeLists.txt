find_package(GTest REQUIRED)
include(GoogleTest)

# kdes_add_test(<name> SOURCES <files...> LAYERS <layers...> [LIBS <targets...>])
# One GoogleTest binary; its tests are registered with ctest one by one. Tests find the
# shared real data through KDES_SHARED_DIR and skip (GTEST_SKIP) when it is absent.
function(kdes_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LAYERS;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  kdes_link_layers(${name} ${T_LAYERS})
  # OpenCV's imgcodecs writes the tests' PNG fixtures (libkdes decodes with libpng).
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main opencv_imgcodecs ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_compile_definitions(${name} PRIVATE
    KDES_SHARED_DIR="${KDES_SHARED_DIR}"
    KDES_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KDES_BINARY_DIR="${PROJECT_BINARY_DIR}")
  kdes_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Each test/<layer>/<unit>.cmake declares its test binaries with kdes_add_test (one file
# per unit, so people working on different units never edit the same file).
file(GLOB test_decls CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cmake)
list(FILTER test_decls EXCLUDE REGEX "/consumer/")
foreach(f ${test_decls})
  get_filename_component(dir ${f} DIRECTORY)
  set(KDES_TEST_DIR ${dir})
  include(${f})
endforeach()

# Install into a temporary prefix and build a consumer project against it. Not in the
# sanitizer build: the consumer is an ordinary (uninstrumented) project, and linking it to
# an ASan-instrumented libkdes is not a configuration users have; the Release pass tests it.
if(NOT KDES_SANITIZE)
  add_test(NAME install_and_consume
    COMMAND ${CMAKE_COMMAND} -DKDES_BINARY_DIR=${PROJECT_BINARY_DIR}
            -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
            -DKDES_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
  set_tests_properties(install_and_consume PROPERTIES TIMEOUT 900)
endif()

# Every #include obeys the layer order (docs/architecture.md, the DEPENDS of src/*/CMakeLists.txt);
# the second test runs the check on a tree with one violation and must fail.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME include_layers COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME include_layers_detects_violation COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
  ${CMAKE_CURRENT_SOURCE_DIR}/data/layers_violation)
set_tests_properties(include_layers_detects_violation PROPERTIES
  PASS_REGULAR_EXPRESSION "layer low includes \"kdes/high/y.h\" of layer high")
