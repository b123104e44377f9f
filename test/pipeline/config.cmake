kdes_add_test(test_config SOURCES ${KDES_TEST_DIR}/config_test.cpp
  LAYERS core geometry image features covariance pooling learning pipeline eval)
