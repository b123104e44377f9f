# kdes_train's memory budget (--memory-limit) and its out-of-core path, through the library
# (eval::openStoreTraining / evaluateStore) and the built kdes_train, on a synthetic store.
kdes_add_test(test_out_of_core SOURCES ${KDES_TEST_DIR}/out_of_core_test.cpp
  LAYERS core io learning pipeline eval)
add_dependencies(test_out_of_core kdes_train)
