# SPDX-License-Identifier: MIT
# The release tarball (label client): client.package.build runs scripts/package.sh on
# this build into package-test/, then client.package.<host>.<backend> unpack it into a
# fresh temporary folder each and run the C, Python and C# hosts against it with no
# LD_LIBRARY_PATH, on Embree and on Vulkan (lavapipe, asked for explicitly), checking from
# the loader's log that Embree, oneTBB and Bullet came from the tarball
# (tests/client/package/run_package_test.sh); unity is the C# host of the Unity package's
# Runtime/ and Plugins/x86_64/. client.unity.package_layout checks that package's layout
# (engines/unity/check_package_layout.py). Included from tests/client/CMakeLists.txt.

set(_package_hosts c cmake python csharp unity)
set(_package_backends embree vulkan_rt)
# The CMake host is the install test's program, which runs on AUTO.
set(_package_backends_cmake auto)
set(_package_tests "")
foreach(host IN LISTS _package_hosts)
  set(_backends ${_package_backends})
  if(host STREQUAL "cmake")
    set(_backends ${_package_backends_cmake})
  endif()
  foreach(backend IN LISTS _backends)
    list(APPEND _package_tests client.package.${host}.${backend})
  endforeach()
endforeach()

find_program(CINETRACK_PATCHELF NAMES patchelf)
mark_as_advanced(CINETRACK_PATCHELF)
set(_package_skip "")
if(CINETRACK_SANITIZE)
  set(_package_skip "the library is built with sanitizers (CINETRACK_SANITIZE); the tarball is made from the release build")
elseif(NOT CINETRACK_PATCHELF)
  set(_package_skip "patchelf not found (scripts/setup-deps.sh installs it); scripts/package.sh needs it")
elseif(NOT CINETRACK_PKG_CONFIG)
  set(_package_skip "pkg-config not found; the C host is built with the tarball's pkg-config file")
elseif(NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  set(_package_skip "the tarball is made for Linux only")
endif()

if(_package_skip)
  foreach(t IN LISTS _package_tests ITEMS client.package.build client.unity.package_layout)
    cinetrack_skipped_test(${t} "${_package_skip}")
  endforeach()
  return()
endif()

set(_package_dir ${CMAKE_CURRENT_BINARY_DIR}/package-test)
set(_package_tarball ${_package_dir}/cinetrack-${PROJECT_VERSION}-linux-x86_64.tar.gz)
add_test(NAME client.package.build
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/package.sh ${PROJECT_BINARY_DIR} ${_package_dir})
set_tests_properties(client.package.build PROPERTIES
  LABELS client FIXTURES_SETUP cinetrack_package TIMEOUT 300)

if(CINETRACK_PYTHON3)
  add_test(NAME client.unity.package_layout
           COMMAND ${CINETRACK_PYTHON3} ${PROJECT_SOURCE_DIR}/engines/unity/check_package_layout.py --tarball
                   ${_package_tarball} ${PROJECT_VERSION} ${PROJECT_SOURCE_DIR}/capi/bindings/csharp)
  set_tests_properties(client.unity.package_layout PROPERTIES
    LABELS client FIXTURES_REQUIRED cinetrack_package TIMEOUT 120)
else()
  cinetrack_skipped_test(client.unity.package_layout "python3 not found")
endif()

foreach(host IN LISTS _package_hosts)
  set(_tools "")
  set(_missing "")
  if(host STREQUAL "c")
    set(_tools ${CMAKE_C_COMPILER})
  elseif(host STREQUAL "cmake")
    set(_tools ${CMAKE_COMMAND} ${CMAKE_C_COMPILER} ${CMAKE_MAKE_PROGRAM})
    if(NOT CMAKE_GENERATOR STREQUAL "Ninja")
      set(_missing "the CMake host is built with Ninja; this build uses ${CMAKE_GENERATOR}")
    endif()
  elseif(host STREQUAL "python")
    set(_tools ${CINETRACK_PYTHON3})
    if(NOT CINETRACK_PYTHON3)
      set(_missing "python3 not found")
    endif()
  else()
    set(_tools ${CINETRACK_MCS} ${CINETRACK_MONO})
    if(_csharp_missing)
      set(_missing "${_csharp_missing} not found")
    endif()
  endif()
  set(_backends ${_package_backends})
  if(host STREQUAL "cmake")
    set(_backends ${_package_backends_cmake})
  endif()
  foreach(backend IN LISTS _backends)
    set(_name client.package.${host}.${backend})
    if(_missing)
      cinetrack_skipped_test(${_name} "${_missing}")
      continue()
    endif()
    if(backend STREQUAL "vulkan_rt" AND NOT CINETRACK_WITH_VULKAN)
      cinetrack_skipped_test(${_name} "built without the Vulkan backend (CINETRACK_WITH_VULKAN=OFF)")
      continue()
    endif()
    add_test(NAME ${_name}
             COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/package/run_package_test.sh ${host} ${backend}
                     ${_package_tarball} ${PROJECT_SOURCE_DIR} ${_tools})
    set_tests_properties(${_name} PROPERTIES
      LABELS client FIXTURES_REQUIRED cinetrack_package TIMEOUT 300 SKIP_RETURN_CODE 77)
  endforeach()
endforeach()

unset(_package_dir)
unset(_package_tarball)
unset(_package_tests)
unset(_package_skip)
