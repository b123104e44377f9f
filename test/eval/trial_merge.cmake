# Per-trial reports (--only-trial) merged into the full protocol's report: identical JSON and report.
kdes_add_test(test_trial_merge SOURCES ${KDES_TEST_DIR}/trial_merge_test.cpp
  LAYERS core geometry image features covariance pooling learning pipeline eval)
