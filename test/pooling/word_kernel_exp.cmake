kdes_add_test(test_word_kernel_exp SOURCES ${KDES_TEST_DIR}/word_kernel_exp_test.cpp LAYERS core pooling)
