# The library calls behind the apps against the built apps (same files, same metrics, same
# printed values): a divergence between the CLI and the library fails here.
kdes_add_test(test_library_cli_parity SOURCES ${KDES_TEST_DIR}/library_cli_parity_test.cpp
  LAYERS core io geometry image features covariance pooling learning pipeline eval LIBS Eigen3::Eigen)
foreach(app kdes_extract kdes_train kdes_predict kdes_info)
  if(TARGET ${app})
    add_dependencies(test_library_cli_parity ${app})
  endif()
endforeach()
