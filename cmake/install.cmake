# cmake --install BUILD --prefix P: headers, the static library, the innik
# CLI and a CMake package (find_package(innik) -> innik::innik).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(INNIK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/innik)
install(TARGETS innik EXPORT innikTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/innik
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET innik_cli)
  install(TARGETS innik_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT innikTargets NAMESPACE innik:: FILE innikTargets.cmake
  DESTINATION ${INNIK_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/innikConfig.cmake.in
  ${PROJECT_BINARY_DIR}/innikConfig.cmake INSTALL_DESTINATION ${INNIK_CMAKE_DIR})
# 0.x: minor versions may break the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/innikConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/innikConfig.cmake ${PROJECT_BINARY_DIR}/innikConfigVersion.cmake
  DESTINATION ${INNIK_CMAKE_DIR})
