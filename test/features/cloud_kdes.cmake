kdes_add_test(test_cloud_kdes SOURCES ${KDES_TEST_DIR}/cloud_kdes_test.cpp LAYERS core geometry features)
