# Determinism: features, codebooks, models and reports bit-identical across thread counts
# and runs with the same seeds; drives the built apps (KDES_BINARY_DIR/apps), skips when
# they are absent.
kdes_add_test(test_determinism SOURCES ${KDES_TEST_DIR}/determinism_test.cpp LAYERS frames)
