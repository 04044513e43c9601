# Installs headers, libraries, the relief command and a CMake package, so that an outside project
# can `find_package(relief CONFIG REQUIRED)` and link `relief::relief` (and relief::io, relief::sim).
include(CMakePackageConfigHelpers)

set(RELIEF_INSTALL_TARGETS relief)
foreach(target relief_io relief_sim relief_cli)
  if(TARGET ${target})
    list(APPEND RELIEF_INSTALL_TARGETS ${target})
  endif()
endforeach()

install(TARGETS ${RELIEF_INSTALL_TARGETS} EXPORT reliefTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/relief DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT reliefTargets NAMESPACE relief:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/relief)

# What the package config must find again for the static libraries' own dependencies.
set(RELIEF_PKG_OPENCL OFF)
if(TARGET OpenCL::OpenCL)
  set(RELIEF_PKG_OPENCL ON)
endif()
set(RELIEF_PKG_IO OFF)
if(TARGET relief_io)
  set(RELIEF_PKG_IO ON)
endif()
set(RELIEF_PKG_SIM OFF)
if(TARGET relief_sim)
  set(RELIEF_PKG_SIM ON)
endif()

configure_package_config_file(cmake/relief-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/relief-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/relief)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/relief-config-version.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/relief-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/relief-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/relief)
