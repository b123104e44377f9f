kdes_add_test(test_eval SOURCES ${KDES_TEST_DIR}/protocols_test.cpp ${KDES_TEST_DIR}/metrics_test.cpp LAYERS core geometry image features covariance pooling learning pipeline eval)
