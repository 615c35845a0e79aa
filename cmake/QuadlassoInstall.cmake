include(CMakePackageConfigHelpers)

install(TARGETS quadlasso quadlasso_gmsh EXPORT quadlassoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS quadlasso_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/quadlasso DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(EXPORT quadlassoTargets NAMESPACE quadlasso:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadlasso)

configure_package_config_file(cmake/quadlassoConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/quadlassoConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadlasso)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/quadlassoConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/quadlassoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/quadlassoConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadlasso)
