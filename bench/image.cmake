kdes_add_bench(bench_image SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/image_bench.cpp LAYERS core frames image)
