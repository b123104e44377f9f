# The frames layer: file names (FrameId), the PNG codec (against OpenCV's), the PNG loader and its errors,
# the object-only reduction, the dataset scanner.
kdes_add_test(test_frames SOURCES ${KDES_TEST_DIR}/frame_id_test.cpp ${KDES_TEST_DIR}/rgbd_frame_test.cpp
  ${KDES_TEST_DIR}/dataset_test.cpp ${KDES_TEST_DIR}/png_codec_test.cpp ${KDES_TEST_DIR}/object_only_test.cpp
  LAYERS frames LIBS PNG::PNG)
