# SPDX-License-Identifier: MIT
# The install test, run by ctest in three steps (tests/client/install.cmake):
#   -DMODE=install       cmake --install the already built tree into PREFIX and check the
#                        layout: SONAME links, headers, CMake package, pkg-config file, and
#                        that no private dependency leaks into the exported interface.
#   -DMODE=find_package  configure and build this folder's host project against PREFIX
#                        with -DCMAKE_PREFIX_PATH and run it.
#   -DMODE=pkg_config    compile main.c with $(pkg-config --cflags --libs cinetrack) and
#                        PKG_CONFIG_PATH pointing into PREFIX, and run it.
# Nothing of the project is rebuilt: the library is the one ctest is testing.
#
# Inputs: MODE BUILD_DIR PROJECT_SOURCE PREFIX WORK_DIR SOURCE_DIR LIBDIR VERSION SOVERSION
#         GENERATOR C_COMPILER [MAKE_PROGRAM] [PKG_CONFIG] [SANITIZE_FLAGS] [WITH_EMBREE]
cmake_minimum_required(VERSION 3.16)

foreach(var MODE BUILD_DIR PROJECT_SOURCE PREFIX WORK_DIR SOURCE_DIR LIBDIR VERSION SOVERSION GENERATOR C_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_install_test.cmake: ${var} is not set")
  endif()
endforeach()

set(failures 0)
macro(check condition_text)
  if(NOT (${ARGN}))
    message(SEND_ERROR "install test: ${condition_text}")
    math(EXPR failures "${failures} + 1")
  endif()
endmacro()

# Runs a command, echoing it; fails the test with its output when it fails.
function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REPLACE ";" " " line "${ARGN}")
  message(STATUS "${what}: ${line}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}${err}" PARENT_SCOPE)
endfunction()

set(lib "${PREFIX}/${LIBDIR}")
set(cmakedir "${lib}/cmake/cinetrack")

if(MODE STREQUAL "install")
  file(REMOVE_RECURSE "${PREFIX}")
  run_step("install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}" --component cinetrack)

  # The library and its SONAME chain: .so -> .so.MAJOR -> .so.MAJOR.MINOR.PATCH.
  set(real "libcinetrack.so.${VERSION}")
  set(soname "libcinetrack.so.${SOVERSION}")
  check("${lib}/${real} is missing or a link" EXISTS "${lib}/${real}" AND NOT IS_SYMLINK "${lib}/${real}")
  check("${lib}/${soname} is not a symbolic link" IS_SYMLINK "${lib}/${soname}")
  check("${lib}/libcinetrack.so is not a symbolic link" IS_SYMLINK "${lib}/libcinetrack.so")
  if(IS_SYMLINK "${lib}/${soname}" AND IS_SYMLINK "${lib}/libcinetrack.so")
    file(READ_SYMLINK "${lib}/${soname}" to_real)
    file(READ_SYMLINK "${lib}/libcinetrack.so" to_soname)
    check("${soname} points to ${to_real}, not ${real}" to_real STREQUAL real)
    check("libcinetrack.so points to ${to_soname}, not ${soname}" to_soname STREQUAL soname)
  endif()

  # Every public header, and nothing of the implementation.
  file(GLOB source_headers RELATIVE "${PROJECT_SOURCE}/capi/include/cinetrack"
       "${PROJECT_SOURCE}/capi/include/cinetrack/*.h")
  check("no header found in the source tree" source_headers)
  foreach(h IN LISTS source_headers)
    check("include/cinetrack/${h} was not installed" EXISTS "${PREFIX}/include/cinetrack/${h}")
  endforeach()
  file(GLOB_RECURSE installed_headers RELATIVE "${PREFIX}" "${PREFIX}/*.h" "${PREFIX}/*.hpp")
  foreach(h IN LISTS installed_headers)
    check("unexpected header ${h} installed" h MATCHES "^include/cinetrack/[^/]+\\.h$")
  endforeach()

  # The CMake package.
  foreach(f cinetrackConfig.cmake cinetrackConfigVersion.cmake cinetrackTargets.cmake)
    check("${cmakedir}/${f} is missing" EXISTS "${cmakedir}/${f}")
  endforeach()
  file(GLOB target_files "${cmakedir}/cinetrackTargets*.cmake")
  foreach(f IN LISTS target_files)
    file(READ "${f}" text)
    # The core, the backend and their dependencies are private to the shared library.
    foreach(word cinetrack_sdk cinetrack_embree embree TBB tbb Eigen nlohmann Bullet Threads
                 INTERFACE_LINK_LIBRARIES)
      string(FIND "${text}" "${word}" at)
      check("${f} mentions ${word}: a private dependency leaks into the exported interface"
            at EQUAL -1)
    endforeach()
    string(FIND "${text}" "${BUILD_DIR}" at)
    check("${f} names the build tree" at EQUAL -1)
  endforeach()
  file(READ "${cmakedir}/cinetrackTargets.cmake" text)
  string(FIND "${text}" "cinetrack::cinetrack" at)
  check("cinetrackTargets.cmake does not define cinetrack::cinetrack" NOT at EQUAL -1)

  # The pkg-config file, relocatable.
  set(pc "${lib}/pkgconfig/cinetrack.pc")
  check("${pc} is missing" EXISTS "${pc}")
  if(EXISTS "${pc}")
    file(READ "${pc}" text)
    string(FIND "${text}" "${BUILD_DIR}" at)
    check("cinetrack.pc names the build tree" at EQUAL -1)
    check("cinetrack.pc has no -lcinetrack" text MATCHES "Libs:[^\n]*-lcinetrack")
    check("cinetrack.pc is not version ${VERSION}" text MATCHES "Version: ${VERSION}")
  endif()

  # The installed library's dynamic section: the system's Embree and TBB are run-time
  # dependencies, and no RPATH/RUNPATH points back into the build tree.
  find_program(READELF readelf)
  if(READELF AND EXISTS "${lib}/${real}")
    execute_process(COMMAND "${READELF}" -d "${lib}/${real}" OUTPUT_VARIABLE dynamic)
    check("the SONAME is not ${soname}" dynamic MATCHES "\\(SONAME\\)[^\n]*\\[${soname}\\]")
    if(WITH_EMBREE)
      check("libcinetrack does not depend on libembree3 at run time" dynamic MATCHES "NEEDED[^\n]*libembree3")
      check("libcinetrack does not depend on libtbb at run time" dynamic MATCHES "NEEDED[^\n]*libtbb")
    endif()
    string(FIND "${dynamic}" "${BUILD_DIR}" at)
    check("the installed library's RPATH/RUNPATH names the build tree" at EQUAL -1)
  endif()

elseif(MODE STREQUAL "find_package")
  set(work "${WORK_DIR}/find_package")
  file(REMOVE_RECURSE "${work}")
  set(configure "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${work}" -G "${GENERATOR}"
      "-DCMAKE_C_COMPILER=${C_COMPILER}" -DCMAKE_BUILD_TYPE=Release
      "-DCMAKE_PREFIX_PATH=${PREFIX}"
      # Only the prefix may answer: no package registry, no system-wide copy first.
      -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
  if(MAKE_PROGRAM)
    list(APPEND configure "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
  endif()
  if(SANITIZE_FLAGS)
    list(APPEND configure "-DCMAKE_C_FLAGS=${SANITIZE_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${SANITIZE_FLAGS}")
  endif()
  run_step("configure" ${configure})
  file(STRINGS "${work}/CMakeCache.txt" found REGEX "^cinetrack_DIR:")
  string(REGEX REPLACE "^[^=]*=" "" found "${found}")
  file(REAL_PATH "${found}" found_real)
  file(REAL_PATH "${cmakedir}" expected_real)
  check("find_package found ${found_real}, not the installed ${expected_real}"
        found_real STREQUAL expected_real)
  run_step("build" "${CMAKE_COMMAND}" --build "${work}")
  run_step("run" "${work}/app")
  message(STATUS "${step_output}")
  check("the app did not print the version ${VERSION}" step_output MATCHES "cinetrack ${VERSION} ")

elseif(MODE STREQUAL "pkg_config")
  if(NOT PKG_CONFIG)
    message(FATAL_ERROR "install test: PKG_CONFIG is not set")
  endif()
  set(work "${WORK_DIR}/pkg_config")
  file(REMOVE_RECURSE "${work}")
  file(MAKE_DIRECTORY "${work}")
  set(env "${CMAKE_COMMAND}" -E env "PKG_CONFIG_PATH=${lib}/pkgconfig")

  run_step("modversion" ${env} "${PKG_CONFIG}" --modversion cinetrack)
  string(STRIP "${step_output}" modversion)
  check("pkg-config --modversion says ${modversion}, not ${VERSION}" modversion STREQUAL VERSION)
  run_step("includedir" ${env} "${PKG_CONFIG}" --variable=includedir cinetrack)
  string(STRIP "${step_output}" includedir)
  file(REAL_PATH "${includedir}" includedir_real)
  file(REAL_PATH "${PREFIX}/include" expected_real)
  check("pkg-config's includedir ${includedir_real} is not ${expected_real}" includedir_real STREQUAL expected_real)

  # The way the docs tell a Makefile user to build: cc ... $(pkg-config --cflags --libs).
  run_step("compile" ${env} sh -c
           "\"$0\" -std=c99 -Wall -Wextra -pedantic -Werror ${SANITIZE_FLAGS} -o \"$1\" \"$2\" $(\"$3\" --cflags --libs cinetrack)"
           "${C_COMPILER}" "${work}/app" "${SOURCE_DIR}/main.c" "${PKG_CONFIG}")
  run_step("run" "${CMAKE_COMMAND}" -E env "LD_LIBRARY_PATH=${lib}" "${work}/app")
  message(STATUS "${step_output}")
  check("the app did not print the version ${VERSION}" step_output MATCHES "cinetrack ${VERSION} ")

else()
  message(FATAL_ERROR "run_install_test.cmake: unknown MODE ${MODE}")
endif()

if(failures GREATER 0)
  message(FATAL_ERROR "install test (${MODE}): ${failures} check(s) failed")
endif()
message(STATUS "install test (${MODE}): passed")
