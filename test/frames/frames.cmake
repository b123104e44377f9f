# The frames layer: file names (FrameId), the PNG loader and its errors, the dataset scanner.
kdes_add_test(test_frames SOURCES ${KDES_TEST_DIR}/frame_id_test.cpp ${KDES_TEST_DIR}/rgbd_frame_test.cpp
  ${KDES_TEST_DIR}/dataset_test.cpp ${KDES_TEST_DIR}/object_only_test.cpp LAYERS frames)
