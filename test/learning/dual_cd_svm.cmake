kdes_add_test(test_dual_cd_svm SOURCES ${KDES_TEST_DIR}/dual_cd_svm_test.cpp LAYERS core learning)
