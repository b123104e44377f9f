kdes_add_test(test_kernel_svm SOURCES ${KDES_TEST_DIR}/kernel_svm_test.cpp LAYERS core learning)
