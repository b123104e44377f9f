# Peak RSS and time of loading a feature store, selective versus the previous whole-archive
# load (one process per load; run under /usr/bin/time -v, see the file's header).
kdes_add_bench(bench_feature_store_load SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/feature_store_load_bench.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline)
