# SPDX-License-Identifier: MIT
# The product: one shared library exporting only the ct_* C ABI.
add_library(cinetrack SHARED
  src/ApiBoundary.cpp
  src/BackendFactory.cpp
  src/ContextApi.cpp
  src/SceneApi.cpp
  src/TrackerApi.cpp)
add_library(cinetrack::cinetrack ALIAS cinetrack)
target_include_directories(cinetrack
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cinetrack PRIVATE cinetrack_sdk)
if(CINETRACK_WITH_EMBREE)
  target_link_libraries(cinetrack PRIVATE cinetrack_embree)
  target_compile_definitions(cinetrack PRIVATE CINETRACK_HAS_EMBREE=1)
endif()
if(CINETRACK_WITH_VULKAN)
  target_link_libraries(cinetrack PRIVATE cinetrack_vulkan)
endif()
target_compile_definitions(cinetrack PRIVATE CINETRACK_BUILDING_LIBRARY=1)
set_target_properties(cinetrack PROPERTIES
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
if(CMAKE_C_COMPILER_ID STREQUAL "MSVC" OR CMAKE_CXX_COMPILER_ID STREQUAL "MSVC")
  # MSVC exports what CT_API marks __declspec(dllexport); it has no version script, no
  # --no-undefined (a DLL must always resolve every symbol) and no NODELETE flag.
else()
  # ELF (GNU ld, gold, lld): export only ct_*, refuse undefined symbols at link time.
  target_link_options(cinetrack PRIVATE
    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cinetrack.map -Wl,--no-undefined
    # Hosts such as Mono and Unity unload native plugins at shutdown while TBB worker
    # threads started by the library may still run; staying loaded keeps their code mapped.
    -Wl,-z,nodelete)
  set_property(TARGET cinetrack APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cinetrack.map)
endif()
if(NOT APPLE AND NOT WIN32)
  # The installed library finds the libraries beside it first (a plugin folder, the
  # lib/ of the release tarball): RUNPATH $ORIGIN. RUNPATH rather than RPATH, so that a
  # host's LD_LIBRARY_PATH can still override it.
  set_target_properties(cinetrack PROPERTIES INSTALL_RPATH "$ORIGIN")
  target_link_options(cinetrack PRIVATE -Wl,--enable-new-dtags)
endif()
# Debug information on the ABI's own sources, so that the ABI check (capi/abi/) sees the
# layout of every public struct (each one is read or written by these sources, so its
# definition is described). The release tarball strips it (scripts/package.sh).
option(CINETRACK_ABI_DEBUG_INFO "Describe the public types in libcinetrack's debug information (the ABI check needs it)" ON)
if(CINETRACK_ABI_DEBUG_INFO AND NOT MSVC)
  target_compile_options(cinetrack PRIVATE -g)
endif()
cinetrack_target_defaults(cinetrack)
include(${PROJECT_SOURCE_DIR}/cmake/CinetrackInstall.cmake)
