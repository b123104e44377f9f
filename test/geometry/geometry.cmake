kdes_add_test(test_geometry SOURCES ${KDES_TEST_DIR}/back_projection_test.cpp LAYERS frames geometry)
