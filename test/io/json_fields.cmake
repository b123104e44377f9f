kdes_add_test(test_json_fields SOURCES ${KDES_TEST_DIR}/json_fields_test.cpp LAYERS io)
