kdes_add_test(test_cloud_kdes SOURCES ${KDES_TEST_DIR}/cloud_kdes_test.cpp LAYERS core geometry features
  LIBS pcl_io pcl_features pcl_filters)  # the test compares with PCL's own estimators
