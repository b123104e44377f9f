kdes_add_test(test_cloud_fast_kernels SOURCES ${KDES_TEST_DIR}/cloud_fast_kernels_test.cpp LAYERS core geometry features)
