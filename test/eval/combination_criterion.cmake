kdes_add_test(test_combination_criterion SOURCES ${KDES_TEST_DIR}/combination_criterion_test.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline eval)
