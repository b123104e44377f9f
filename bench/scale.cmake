# The paper-scale benchmark (issue 14): writes a feature store of the RGB-D Object
# Dataset's shape (41,877 frames, 51 categories, 300 instances, videos 1, 2, 4) straight in
# the real layout, for kdes_train runs measured with /usr/bin/time -v (BENCHMARKS.md).
kdes_add_bench(bench_scale_store SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scale_store.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline)
