kdes_add_test(test_yaml_json SOURCES ${KDES_TEST_DIR}/yaml_json_test.cpp LAYERS io)
