kdes_add_test(test_cloud_parity SOURCES ${KDES_TEST_DIR}/cloud_parity_test.cpp LAYERS core frames geometry features)
