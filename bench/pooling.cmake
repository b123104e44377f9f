# EMK pooling and k-means; OpenBLAS only for the GEMM comparison (the pooling layer itself uses Eigen).
kdes_add_bench(bench_pooling SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pooling_bench.cpp LAYERS core pooling
  LIBS ${KDES_BLAS_LIBRARY})
