kdes_add_test(test_rbf_grid SOURCES ${KDES_TEST_DIR}/rbf_grid_test.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline)
