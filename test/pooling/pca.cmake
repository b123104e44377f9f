kdes_add_test(test_pca SOURCES ${KDES_TEST_DIR}/pca_test.cpp LAYERS core pooling)
