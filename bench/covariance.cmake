kdes_add_bench(bench_covariance SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/covariance_bench.cpp
  LAYERS frames geometry covariance)
