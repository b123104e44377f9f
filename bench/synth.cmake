kdes_add_bench(bench_synth SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/synth_bench.cpp LAYERS core geometry synth)
