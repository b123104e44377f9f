find_package(benchmark REQUIRED)

# kdes_add_bench(<name> SOURCES <files...> LAYERS <layers...> [LIBS <targets...>])
function(kdes_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LAYERS;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  kdes_link_layers(${name} ${B_LAYERS})
  target_link_libraries(${name} PRIVATE benchmark::benchmark opencv_imgcodecs ${B_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(${name} PRIVATE KDES_SHARED_DIR="${KDES_SHARED_DIR}"
    KDES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  kdes_target_warnings(${name})
endfunction()

# Each bench/<name>.cmake declares its binaries (one file per layer, so helpers working
# on different layers never edit the same file).
file(GLOB bench_decls CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${bench_decls})
  include(${f})
endforeach()
