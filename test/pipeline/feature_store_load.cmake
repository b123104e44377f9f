# FeatureStore::load(path, descriptors) / FeatureStoreReader: selective loads equal full
# loads, checksums of what is read, unread corruption only stops a full load.
kdes_add_test(test_feature_store_load SOURCES ${KDES_TEST_DIR}/feature_store_load_test.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline)
