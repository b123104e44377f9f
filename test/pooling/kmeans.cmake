kdes_add_test(test_kmeans SOURCES ${KDES_TEST_DIR}/kmeans_test.cpp LAYERS core pooling)
