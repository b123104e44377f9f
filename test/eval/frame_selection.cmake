# The tools' frame selection (eval::selectFrames, whyNoFrames) and eval::spreadOf.
kdes_add_test(test_frame_selection SOURCES ${KDES_TEST_DIR}/frame_selection_test.cpp LAYERS core io geometry image features covariance pooling learning pipeline eval)
