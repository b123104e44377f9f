# Frames per second of the full `all` extraction + EMK pooling on real frames (issue 7).
kdes_add_bench(bench_pipeline SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_bench.cpp
  LAYERS core frames geometry image features covariance pooling learning pipeline)
