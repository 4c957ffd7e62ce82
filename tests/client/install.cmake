# SPDX-License-Identifier: MIT
# The install test (label client): installs the already built library into a prefix
# under this build folder and builds two tiny hosts against it, one through
# find_package(cinetrack) and one through pkg-config. Included from
# tests/client/CMakeLists.txt. See tests/client/install/run_install_test.cmake.

include(GNUInstallDirs)
find_program(CINETRACK_PKG_CONFIG NAMES pkg-config pkgconf)
mark_as_advanced(CINETRACK_PKG_CONFIG)

set(_cinetrack_install_root ${CMAKE_CURRENT_BINARY_DIR}/install-test)
set(_cinetrack_install_args
  -DBUILD_DIR=${PROJECT_BINARY_DIR}
  -DPROJECT_SOURCE=${PROJECT_SOURCE_DIR}
  -DPREFIX=${_cinetrack_install_root}/prefix
  -DWORK_DIR=${_cinetrack_install_root}
  -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install
  -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
  -DVERSION=${PROJECT_VERSION}
  -DSOVERSION=${PROJECT_VERSION_MAJOR}
  "-DGENERATOR=${CMAKE_GENERATOR}"
  -DC_COMPILER=${CMAKE_C_COMPILER}
  -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
  -DPKG_CONFIG=${CINETRACK_PKG_CONFIG}
  -DWITH_EMBREE=${CINETRACK_WITH_EMBREE})
if(CINETRACK_SANITIZE)
  # The installed library is instrumented: its hosts must load the same runtime first.
  list(APPEND _cinetrack_install_args "-DSANITIZE_FLAGS=-fsanitize=address,undefined")
endif()
set(_cinetrack_install_script ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)

add_test(NAME client.install.prefix
         COMMAND ${CMAKE_COMMAND} -DMODE=install ${_cinetrack_install_args} -P ${_cinetrack_install_script})
add_test(NAME client.install.find_package
         COMMAND ${CMAKE_COMMAND} -DMODE=find_package ${_cinetrack_install_args} -P ${_cinetrack_install_script})
set_tests_properties(client.install.prefix PROPERTIES
  LABELS client FIXTURES_SETUP cinetrack_installed TIMEOUT 120)
set_tests_properties(client.install.find_package PROPERTIES
  LABELS client FIXTURES_REQUIRED cinetrack_installed TIMEOUT 300)
if(CINETRACK_PKG_CONFIG)
  add_test(NAME client.install.pkg_config
           COMMAND ${CMAKE_COMMAND} -DMODE=pkg_config ${_cinetrack_install_args} -P ${_cinetrack_install_script})
  set_tests_properties(client.install.pkg_config PROPERTIES
    LABELS client FIXTURES_REQUIRED cinetrack_installed TIMEOUT 300)
else()
  message(WARNING "cinetrack: pkg-config not found, client.install.pkg_config is not registered")
endif()

unset(_cinetrack_install_root)
unset(_cinetrack_install_args)
unset(_cinetrack_install_script)
