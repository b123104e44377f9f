kdes_add_test(test_covariance SOURCES ${KDES_TEST_DIR}/covariance_test.cpp LAYERS frames geometry covariance LIBS pcl_io)
kdes_add_test(test_covariance_scale SOURCES ${KDES_TEST_DIR}/covariance_scale_test.cpp
  LAYERS core frames geometry covariance synth)
