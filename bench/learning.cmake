kdes_add_bench(bench_learning SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/learning_bench.cpp LAYERS core learning)
