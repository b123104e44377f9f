# ModelArchiveWriter: streamed archives equal to in-memory saves, any row order, clean
# errors on a file-size limit (child process) and a full tmpfs (root only, else skipped).
kdes_add_test(test_model_archive_writer SOURCES ${KDES_TEST_DIR}/model_archive_writer_test.cpp LAYERS io LIBS Eigen3::Eigen)
