kdes_add_bench(bench_rbf_grid SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rbf_grid_bench.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline)
