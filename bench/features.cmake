kdes_add_bench(bench_features SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/features_bench.cpp LAYERS core frames geometry features
  LIBS pcl_features)  # PCL's own estimators as baselines
# Validation of KPCAShape's gamma on the shared sample (not a timing benchmark).
kdes_add_bench(features_kpca_gamma SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/features_kpca_gamma.cpp LAYERS core frames geometry features)
