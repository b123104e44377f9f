kdes_add_test(test_real_sample SOURCES ${KDES_TEST_DIR}/real_sample_test.cpp
  LAYERS core frames geometry image features covariance pooling learning pipeline eval)
