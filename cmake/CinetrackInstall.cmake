# SPDX-License-Identifier: MIT
# Install rules of the product: the shared library (with its SONAME links), the public C
# headers, a relocatable CMake package (cinetrack::cinetrack) and a pkg-config file.
#
# Included once, at the end of capi/CMakeLists.txt, after the target `cinetrack` exists:
#   include(${PROJECT_SOURCE_DIR}/cmake/CinetrackInstall.cmake)
#
# Everything goes into the component "cinetrack", so
#   cmake --install <build> --prefix <dir> [--component cinetrack]
# installs exactly what a host needs to compile and link against the C ABI.
#
# What a host sees: the library and include/cinetrack/*.h, nothing else. The core
# (cinetrack_sdk), the Embree backend and their dependencies (Eigen, TBB, Bullet,
# nlohmann_json) are linked PRIVATE into the shared library, so they are not part of the
# exported link interface: the installed libcinetrack.so needs the system's libembree3,
# libtbb and Bullet libraries at run time only (DT_NEEDED), and a host needs none of their
# development packages.

include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(NOT TARGET cinetrack)
  message(FATAL_ERROR "CinetrackInstall.cmake: include it after add_library(cinetrack ...)")
endif()

set(CINETRACK_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/cinetrack"
    CACHE STRING "Where the CMake package of cinetrack is installed, relative to the prefix")
mark_as_advanced(CINETRACK_INSTALL_CMAKEDIR)

# The library and its SONAME links (libcinetrack.so -> libcinetrack.so.0 ->
# libcinetrack.so.0.1.0); on Windows the DLL goes to bin/ and the import library to lib/.
install(TARGETS cinetrack
  EXPORT cinetrackTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cinetrack NAMELINK_COMPONENT cinetrack
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cinetrack
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cinetrack)
# (The include directory reaches the exported target through the target's own
# $<INSTALL_INTERFACE:include>.)

# The public headers: every C header of capi/include/cinetrack (cinetrack.h and the
# header-only helpers beside it).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/capi/include/cinetrack
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT cinetrack
  FILES_MATCHING PATTERN "*.h")

# The CMake package: cinetrackConfig.cmake, its version file and the exported targets.
install(EXPORT cinetrackTargets
  NAMESPACE cinetrack::
  FILE cinetrackTargets.cmake
  DESTINATION ${CINETRACK_INSTALL_CMAKEDIR}
  COMPONENT cinetrack)

configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/cinetrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/cinetrackConfig.cmake
  INSTALL_DESTINATION ${CINETRACK_INSTALL_CMAKEDIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR)

# The soname carries the major version, so the package promises the same: any 0.x.y
# satisfies find_package(cinetrack 0.1), 1.0 does not.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/cmake/cinetrackConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)

install(FILES
  ${PROJECT_BINARY_DIR}/cmake/cinetrackConfig.cmake
  ${PROJECT_BINARY_DIR}/cmake/cinetrackConfigVersion.cmake
  DESTINATION ${CINETRACK_INSTALL_CMAKEDIR}
  COMPONENT cinetrack)

# The pkg-config file. Its prefix is derived from its own location (${pcfiledir}), so the
# installed tree stays usable wherever `cmake --install --prefix` put it and wherever it
# is moved afterwards.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  # Absolute directories (a distribution's packaging) are taken as they are.
  set(CINETRACK_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(CINETRACK_PC_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
  set(CINETRACK_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
else()
  set(_cinetrack_pcdir "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig")
  file(RELATIVE_PATH _cinetrack_up "${_cinetrack_pcdir}" "/prefix")
  string(REGEX REPLACE "/$" "" _cinetrack_up "${_cinetrack_up}")
  set(CINETRACK_PC_PREFIX "\${pcfiledir}/${_cinetrack_up}")
  set(CINETRACK_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(CINETRACK_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  unset(_cinetrack_pcdir)
  unset(_cinetrack_up)
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/cinetrack.pc.in ${PROJECT_BINARY_DIR}/cmake/cinetrack.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cmake/cinetrack.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
  COMPONENT cinetrack)
