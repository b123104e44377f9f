kdes_add_test(test_linear_svm SOURCES ${KDES_TEST_DIR}/linear_svm_test.cpp LAYERS core learning)
