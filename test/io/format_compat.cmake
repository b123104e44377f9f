kdes_add_test(test_format_compat SOURCES ${KDES_TEST_DIR}/format_compat_test.cpp
  LAYERS core frames io geometry image features covariance pooling learning pipeline LIBS kdes_ext::xxhash)
