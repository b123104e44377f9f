kdes_add_test(test_synth
  SOURCES ${KDES_TEST_DIR}/render_test.cpp ${KDES_TEST_DIR}/generator_test.cpp
  LAYERS core frames geometry synth)
