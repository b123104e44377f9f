# The kdes Python module (pybind11), built when pybind11 is found (Debian: pybind11-dev,
# python3-pybind11), installed into <prefix>/<KDES_PYTHON_INSTALL_DIR>/kdes. Choose the
# interpreter with -DPython_EXECUTABLE=... (the tests need NumPy, pytest, scikit-learn).
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT pybind11_FOUND)
  message(STATUS "kdes: pybind11 not found: the Python module is not built (apt-get install pybind11-dev python3-pybind11)")
  return()
endif()
message(STATUS "kdes: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")

# The C++ in a few translation units (pybind11 compiles slowly).
pybind11_add_module(kdes_python MODULE NO_EXTRAS src/module.cpp src/pipeline.cpp)
set_target_properties(kdes_python PROPERTIES OUTPUT_NAME _kdes
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/kdes)
target_link_libraries(kdes_python PRIVATE kdes::kdes)
# The build tree's package: kdes/__init__.py beside _kdes*.so (tests: PYTHONPATH=<build>/python).
configure_file(kdes/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/kdes/__init__.py COPYONLY)

set(KDES_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE STRING "Where the kdes package is installed, relative to the prefix (PYTHONPATH=<prefix>/<this>)")
file(RELATIVE_PATH kdes_py_to_lib "/p/${KDES_PYTHON_INSTALL_DIR}/kdes" "/p/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(kdes_python PROPERTIES INSTALL_RPATH "$ORIGIN/${kdes_py_to_lib}")
install(TARGETS kdes_python LIBRARY DESTINATION ${KDES_PYTHON_INSTALL_DIR}/kdes)
install(FILES kdes/__init__.py DESTINATION ${KDES_PYTHON_INSTALL_DIR}/kdes)

if(KDES_BUILD_TESTS)
  # The C++ API's outputs for the comparisons in tests/test_kdes.py.
  add_executable(kdes_python_reference tests/reference.cpp)
  target_link_libraries(kdes_python_reference PRIVATE kdes::kdes)
  kdes_target_warnings(kdes_python_reference)
  add_test(NAME python_bindings
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_bindings PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};KDES_SOURCE_DIR=${PROJECT_SOURCE_DIR};KDES_SHARED_DIR=${KDES_SHARED_DIR};KDES_BINARY_DIR=${PROJECT_BINARY_DIR};KDES_PY_REFERENCE=$<TARGET_FILE:kdes_python_reference>")
  add_dependencies(kdes_python_reference kdes_python)
endif()
