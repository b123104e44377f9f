# Scores of the dataset's .pcd clouds against the PNG frames of the same views (issue 17,
# item 4): the object-only description (object_only.enabled) makes them agree; models
# trained on the real sample through the built apps.
kdes_add_test(test_pcd_object_only SOURCES ${KDES_TEST_DIR}/pcd_object_only_test.cpp
  LAYERS core frames io geometry image features covariance pooling learning pipeline eval)
foreach(app kdes_extract kdes_train kdes_predict)
  if(TARGET ${app})
    add_dependencies(test_pcd_object_only ${app})
  endif()
endforeach()
