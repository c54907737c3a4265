# `cmake --install build/release --prefix P`: the command line, the libraries and public headers, a
# CMake package (find_package(rovbench CONFIG) gives rovbench::rovbench and one target per layer),
# the fuzzy rule bases, the viewer's page and the Python package.
include(CMakePackageConfigHelpers)

get_property(rovbench_layers GLOBAL PROPERTY ROVBENCH_LAYERS)
install(TARGETS ${rovbench_layers} EXPORT rovbenchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS rovbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/rovbench DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/rovbench/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rovbench)

set(ROVBENCH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rovbench)
install(EXPORT rovbenchTargets NAMESPACE rovbench:: DESTINATION ${ROVBENCH_CMAKE_DIR})
configure_package_config_file(cmake/rovbenchConfig.cmake.in ${PROJECT_BINARY_DIR}/rovbenchConfig.cmake
  INSTALL_DESTINATION ${ROVBENCH_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rovbenchConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rovbenchConfig.cmake ${PROJECT_BINARY_DIR}/rovbenchConfigVersion.cmake
  DESTINATION ${ROVBENCH_CMAKE_DIR})

# Data the libraries and the command line read at run time, under share/rovbench.
install(DIRECTORY data/fuzzy DESTINATION ${CMAKE_INSTALL_DATADIR}/rovbench)
install(DIRECTORY vehicles examples scenarios suites DESTINATION ${CMAKE_INSTALL_DATADIR}/rovbench)
if(ROVBENCH_BUILD_WEB)
  install(DIRECTORY ${ROVBENCH_WEB_OUT}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rovbench/web)
endif()

# The Python package into P's site directory (lib/pythonX.Y/site-packages), importable with that
# directory on PYTHONPATH and no build tree.
if(TARGET rovbench_python)
  set(ROVBENCH_PYTHON_SITE
    ${CMAKE_INSTALL_LIBDIR}/python${ROVBENCH_PYTHON_VERSION}/site-packages)
  install(DIRECTORY ${PROJECT_BINARY_DIR}/python/rovbench DESTINATION ${ROVBENCH_PYTHON_SITE}
    PATTERN "__pycache__" EXCLUDE)
  install(DIRECTORY data/fuzzy DESTINATION ${ROVBENCH_PYTHON_SITE}/rovbench/data)
endif()
