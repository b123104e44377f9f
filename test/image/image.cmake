kdes_add_test(test_image_kdes SOURCES ${KDES_TEST_DIR}/image_kdes_test.cpp LAYERS core frames image)
kdes_add_test(test_image_golden SOURCES ${KDES_TEST_DIR}/image_golden_test.cpp LAYERS core frames image)
