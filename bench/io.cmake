kdes_add_bench(bench_io SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/io_bench.cpp LAYERS frames io geometry LIBS pcl_io)
