# The library is built from one OBJECT library per layer (include/kdes/<layer>,
# src/<layer>); libkdes is their union. Tests link only the layers they exercise, so a
# change in one layer rebuilds and relinks little.
set(KDES_LAYERS "" CACHE INTERNAL "")

# kdes_add_layer(<name> [STANDALONE] SOURCES <files...> DEPENDS <targets...>)
# STANDALONE: not part of libkdes (synth: a test-data renderer, not recognition).
function(kdes_add_layer name)
  cmake_parse_arguments(L "STANDALONE" "" "SOURCES;DEPENDS" ${ARGN})
  set(t kdes_${name})
  if(NOT L_SOURCES)
    return()  # a layer with no sources yet is not a target
  endif()
  add_library(${t} OBJECT ${L_SOURCES})
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
  target_link_libraries(${t} PUBLIC ${L_DEPENDS} OpenMP::OpenMP_CXX)
  kdes_target_warnings(${t})
  # The layers this one depends on (its kdes_<layer> DEPENDS), for kdes_link_layers and
  # scripts/check_layers.py: object files do not propagate through an OBJECT library.
  set(layer_deps "")
  foreach(d ${L_DEPENDS})
    if(d MATCHES "^kdes_([a-z]+)$")
      list(APPEND layer_deps ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY KDES_LAYER_DEPS_${name} ${layer_deps})
  if(NOT L_STANDALONE)
    set(KDES_LAYERS ${KDES_LAYERS} ${name} CACHE INTERNAL "")
  endif()
endfunction()

# The given layers and every layer they depend on, lowest first.
function(kdes_layer_closure out)
  set(result "")
  foreach(layer ${ARGN})
    get_property(deps GLOBAL PROPERTY KDES_LAYER_DEPS_${layer})
    if(deps)
      kdes_layer_closure(below ${deps})
      list(APPEND result ${below})
    endif()
    list(APPEND result ${layer})
  endforeach()
  list(REMOVE_DUPLICATES result)
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# A target (test, bench, app) that links the given layers' objects, the layers below them
# and their external deps. kdes_link_layers(<target> <layer...>)
function(kdes_link_layers target)
  kdes_layer_closure(layers ${ARGN})
  foreach(layer ${layers})
    # Linking an OBJECT library directly adds its objects and usage requirements.
    target_link_libraries(${target} PRIVATE kdes_${layer})
  endforeach()
  # eval reads .pcd files through the module libkdes_pcd.so (src/pcd_reader): a binary with
  # eval's objects finds it on its build RUNPATH (dlopen by name searches it).
  if("eval" IN_LIST layers AND TARGET kdes_pcd)
    add_dependencies(${target} kdes_pcd)
    set_property(TARGET ${target} APPEND PROPERTY BUILD_RPATH $<TARGET_FILE_DIR:kdes_pcd>)
  endif()
endfunction()
