# SPDX-License-Identifier: MIT
# Build options. A backend is on by default when its dependency is found; asking for it
# explicitly (ON) when the dependency is missing is an error rather than a silent skip.

find_package(embree 3.13 QUIET)
set(_embree_default OFF)
if(embree_FOUND)
  set(_embree_default ON)
endif()
option(CINETRACK_WITH_EMBREE "Build the Embree CPU ray backend" ${_embree_default})
if(CINETRACK_WITH_EMBREE AND NOT embree_FOUND)
  find_package(embree 3.13 REQUIRED)
endif()

# The Vulkan ray-tracing backend needs the Vulkan headers and glslc at build time only:
# the loader is opened at run time, so a machine without Vulkan still loads the library.
find_package(Vulkan 1.3 QUIET COMPONENTS glslc)
set(_vulkan_default OFF)
if(TARGET Vulkan::Headers AND Vulkan_GLSLC_EXECUTABLE)
  set(_vulkan_default ON)
endif()
option(CINETRACK_WITH_VULKAN "Build the Vulkan ray-tracing backend" ${_vulkan_default})
if(CINETRACK_WITH_VULKAN AND NOT _vulkan_default)
  message(FATAL_ERROR "cinetrack: CINETRACK_WITH_VULKAN=ON needs the Vulkan headers (libvulkan-dev) "
                      "and glslc; install them or configure with CINETRACK_WITH_VULKAN=OFF")
endif()

option(CINETRACK_BUILD_TESTS "Build the tests" ON)
option(CINETRACK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CINETRACK_BUILD_SAMPLES "Build the samples (demo, runner)" ON)
option(CINETRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(NOT CINETRACK_WITH_EMBREE)
  message(WARNING "cinetrack: building without Embree, the reference CPU backend")
endif()

if(CINETRACK_SANITIZE)
  # Applied to everything, third-party headers included, so that ODR and container
  # overflow checks see one consistent build.
  if(MSVC)
    # MSVC has AddressSanitizer only (no UndefinedBehaviorSanitizer); it links its runtime
    # itself.
    add_compile_options(/fsanitize=address)
  else()
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
  endif()
endif()

# Fuzzing (clang only): every target gets libFuzzer's coverage instrumentation plus ASan
# and UBSan; only the libFuzzer programs of tests/fuzz/ are meant to be built in such a
# configuration (scripts/test.sh --with-fuzz).
option(CINETRACK_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(CINETRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "cinetrack: CINETRACK_FUZZ needs clang (configure with CXX=clang++ CC=clang)")
  endif()
  if(CINETRACK_SANITIZE)
    message(FATAL_ERROR "cinetrack: CINETRACK_FUZZ already brings ASan+UBSan; leave CINETRACK_SANITIZE off")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ThreadSanitizer: a build of its own (it cannot be combined with ASan); only the
# concurrency test and the libraries it needs are built in it (scripts/test.sh --with-tsan).
option(CINETRACK_TSAN "Build with ThreadSanitizer" OFF)
if(CINETRACK_TSAN)
  if(CINETRACK_SANITIZE OR CINETRACK_FUZZ)
    message(FATAL_ERROR "cinetrack: CINETRACK_TSAN cannot be combined with ASan (CINETRACK_SANITIZE, CINETRACK_FUZZ)")
  endif()
  if(MSVC)
    message(FATAL_ERROR "cinetrack: CINETRACK_TSAN needs GCC or clang (MSVC has no ThreadSanitizer)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Warnings every target of ours compiles with; third-party code is included as SYSTEM.
# GCC and clang share the GNU spelling; MSVC gets its equivalents (/W4 is its -Wall
# -Wextra, /permissive- its -Wpedantic, /WX its -Werror).
option(CINETRACK_WERROR "Treat warnings as errors" OFF)
function(cinetrack_target_defaults target)
  if(MSVC)
    target_compile_options(${target} PRIVATE /W4 /permissive-)
    if(CINETRACK_WERROR)
      target_compile_options(${target} PRIVATE /WX)
    endif()
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(CINETRACK_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# The C99 hosts of the ABI (tests/client, samples): strict C99, every warning an error
# whatever CINETRACK_WERROR says, since they prove the public header is clean C.
function(cinetrack_c_host_defaults target)
  set_target_properties(${target} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  if(MSVC)
    target_compile_options(${target} PRIVATE /W4 /WX)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -pedantic -Werror)
    # libm is a library of its own on ELF platforms only.
    target_link_libraries(${target} PRIVATE m)
  endif()
endfunction()

# Ray checks (sdk/ray/GuardedRaySnapshot.h): a non-finite ray, a bug in cinetrack, aborts
# with a report instead of reading Collided. On by default where bugs are hunted: debug,
# sanitizer and fuzz builds.
if(CMAKE_BUILD_TYPE STREQUAL "Debug" OR CINETRACK_SANITIZE OR CINETRACK_FUZZ OR CINETRACK_TSAN)
  set(_ray_checks_default ON)
else()
  set(_ray_checks_default OFF)
endif()
option(CINETRACK_RAY_CHECKS "Abort on a non-finite ray before it reaches a backend" ${_ray_checks_default})
