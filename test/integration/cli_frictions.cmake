# The command-line frictions of issue 17 (a store that is the union of runs, filters that
# parse differently per tool, colour models on depth-only data, .pcd input, codebooks of a
# superset, categories left out): drives the built apps on data/synthetic.
kdes_add_test(test_cli_frictions SOURCES ${KDES_TEST_DIR}/cli_frictions_test.cpp LAYERS core io geometry image features covariance pooling learning pipeline LIBS Eigen3::Eigen)
foreach(app kdes_extract kdes_train kdes_predict kdes_info)
  if(TARGET ${app})
    add_dependencies(test_cli_frictions ${app})
  endif()
endforeach()
