# Bad-input corpus (built at run time under <build>/test/data/bad/) through every app; drives the
# built apps (KDES_BINARY_DIR/apps), skips when they are absent.
kdes_add_test(test_bad_input SOURCES ${KDES_TEST_DIR}/bad_input_test.cpp LAYERS io
  LIBS Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs)
