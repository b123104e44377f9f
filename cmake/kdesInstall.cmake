include(CMakePackageConfigHelpers)

install(TARGETS kdes kdes_synth_lib EXPORT kdesTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The PCD reader module, next to libkdes.so where libkdes looks for it (src/pcd_reader/).
install(TARGETS kdes_pcd LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/kdes DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/include/kdes/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kdes)

set(KDES_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kdes)
install(EXPORT kdesTargets NAMESPACE kdes:: DESTINATION ${KDES_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/kdesConfig.cmake.in
  ${PROJECT_BINARY_DIR}/kdesConfig.cmake INSTALL_DESTINATION ${KDES_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/kdesConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/kdesConfig.cmake ${PROJECT_BINARY_DIR}/kdesConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/kdesPublicDependencies.cmake DESTINATION ${KDES_CMAKE_DIR})

# pkg-config: kdes.pc (Requires: the .pc files of the public headers' dependencies).
# Debian's PCL 1.13 .pc files are unversioned (pcl_common.pc ...).
# Relocatable: the prefix is found from the .pc file's own folder (${pcfiledir}), so an
# install with cmake --install --prefix P works from P.
file(RELATIVE_PATH KDES_PC_UP "/kdes-prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/kdes-prefix")
string(REGEX REPLACE "/$" "" KDES_PC_UP "${KDES_PC_UP}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/kdes.pc.in ${PROJECT_BINARY_DIR}/kdes.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/kdes.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
