kdes_add_test(test_emk SOURCES ${KDES_TEST_DIR}/emk_test.cpp LAYERS core pooling)
