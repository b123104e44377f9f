kdes_add_test(test_classifier_memory SOURCES ${KDES_TEST_DIR}/classifier_memory_test.cpp
  LAYERS core geometry image features covariance pooling learning pipeline eval)
