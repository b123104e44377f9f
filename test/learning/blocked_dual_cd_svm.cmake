kdes_add_test(test_blocked_dual_cd_svm SOURCES ${KDES_TEST_DIR}/blocked_dual_cd_svm_test.cpp LAYERS core learning)
