# The streamed final merge of runExtraction equals the in-memory merge of the same parts.
kdes_add_test(test_streamed_merge SOURCES ${KDES_TEST_DIR}/streamed_merge_test.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline)
