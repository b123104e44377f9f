# ctest driver: install kdes into a temporary prefix and use it as a downstream user would:
#  - the installed tools run without LD_LIBRARY_PATH (install RPATH $ORIGIN/../lib);
#  - the exported kdes::kdes names only the public headers' dependencies and carries
#    cxx_std_17 (test/consumer is a C++14 project that needs C++17 from it);
#  - find_package(kdes) builds test/consumer and the README's C++ blocks (one program);
#  - pkg-config --cflags --libs kdes builds main.cpp as well;
#  - the Python module (when built) imports from the prefix.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
unset(ENV{LD_LIBRARY_PATH})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${KDES_BINARY_DIR} --prefix ${prefix})
foreach(f include/kdes/frames/rgbd_frame.h include/kdes/version.h lib/cmake/kdes/kdesConfig.cmake
          lib/cmake/kdes/kdesConfigVersion.cmake lib/cmake/kdes/kdesPublicDependencies.cmake
          lib/pkgconfig/kdes.pc bin/kdes_info bin/kdes_extract)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
file(GLOB libs ${prefix}/lib/libkdes.so*)
if(NOT libs)
  message(FATAL_ERROR "libkdes.so not installed under ${prefix}/lib")
endif()

# The tools run from the prefix, no LD_LIBRARY_PATH.
run(${prefix}/bin/kdes_info ${KDES_SOURCE_DIR}/data/synthetic --instance box_1 --frames 1)
if(NOT last_output MATCHES "box_1")
  message(FATAL_ERROR "installed kdes_info printed: ${last_output}")
endif()

# The exported target: C++17, and none of the private libraries.
file(GLOB target_files ${prefix}/lib/cmake/kdes/kdesTargets*.cmake)
set(exported "")
foreach(f ${target_files})
  file(READ ${f} t)
  string(APPEND exported "${t}")
endforeach()
if(NOT exported MATCHES "cxx_std_17")
  message(FATAL_ERROR "kdes::kdes does not carry cxx_std_17")
endif()
foreach(private kdes_ext::svm kdes_ext::linear kdes_ext::hdf5 kdes_ext::yaml kdes_ext::blas hdf5 libsvm liblinear openblas)
  if(exported MATCHES "${private}")
    message(FATAL_ERROR "kdes::kdes exports the private dependency ${private}")
  endif()
endforeach()

# The README's C++ blocks: #include lines first, the other lines in order inside main().
file(READ ${KDES_SOURCE_DIR}/README.md readme)
string(REPLACE ";" "@SEMICOLON@" readme "${readme}")  # CMake lists split at ';'
string(REGEX MATCHALL "```cpp\n([^`]*)```" blocks "${readme}")
list(LENGTH blocks nblocks)
if(nblocks LESS 3)
  message(FATAL_ERROR "README.md: expected at least 3 C++ blocks, found ${nblocks}")
endif()
set(includes "")
set(body "")
foreach(b ${blocks})
  string(REGEX REPLACE "^```cpp\n" "" b "${b}")
  string(REGEX REPLACE "```$" "" b "${b}")
  string(REPLACE "\n" ";" lines "${b}")
  foreach(l ${lines})
    if(l MATCHES "^#include")
      string(APPEND includes "${l}\n")
    else()
      string(APPEND body "  ${l}\n")
    endif()
  endforeach()
endforeach()
string(REPLACE "@SEMICOLON@" ";" body "${body}")
file(WRITE ${WORK_DIR}/readme_snippets.cpp "${includes}\nint main() {\n${body}  return 0;\n}\n")

run(${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=Release -DREADME_SNIPPETS=${WORK_DIR}/readme_snippets.cpp)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
run(${WORK_DIR}/build/consumer)
message(STATUS "consumer printed: ${last_output}")
if(NOT last_output MATCHES "category=coffee_mug video=2 points=4 z=1")
  message(FATAL_ERROR "unexpected consumer output: ${last_output}")
endif()

# pkg-config, no CMake.
find_program(PKG_CONFIG pkg-config REQUIRED)
set(ENV{PKG_CONFIG_PATH} ${prefix}/lib/pkgconfig)
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs kdes RESULT_VARIABLE rc OUTPUT_VARIABLE flags
                ERROR_VARIABLE err OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs kdes failed: ${err}")
endif()
separate_arguments(flags UNIX_COMMAND "${flags}")
find_program(CXX NAMES c++ g++ REQUIRED)
run(${CXX} ${CONSUMER_SOURCE_DIR}/main.cpp -o ${WORK_DIR}/consumer_pc ${flags})
run(${WORK_DIR}/consumer_pc)
if(NOT last_output MATCHES "category=coffee_mug video=2 points=4 z=1")
  message(FATAL_ERROR "unexpected output of the pkg-config build: ${last_output}")
endif()

# The Python module, when built: importable from the prefix's site-packages, no
# LD_LIBRARY_PATH (its RPATH reaches <prefix>/lib).
file(GLOB py_packages ${prefix}/lib/python3*/site-packages/kdes)
if(py_packages)
  list(GET py_packages 0 py_package)
  get_filename_component(site ${py_package} DIRECTORY)
  find_program(PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(ENV{PYTHONPATH} ${site})
  run(${PYTHON3} -c "import kdes\nprint('kdes', kdes.__version__, kdes.__file__)")  # no ';': a list separator
  if(NOT last_output MATCHES "kdes [0-9.]+ ${site}/kdes/__init__.py")
    message(FATAL_ERROR "the installed Python module printed: ${last_output}")
  endif()
endif()
