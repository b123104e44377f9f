kdes_add_test(test_block_weights SOURCES ${KDES_TEST_DIR}/block_weights_test.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline eval)
