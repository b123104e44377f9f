# ArchiveReader: entries read one at a time (equal to ModelArchive::load's), checksums of
# read entries, root checksum over stored entry checksums, truncation.
kdes_add_test(test_archive_reader SOURCES ${KDES_TEST_DIR}/archive_reader_test.cpp LAYERS io LIBS Eigen3::Eigen)
