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
target_link_options(cinetrack PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cinetrack.map -Wl,--no-undefined
  # Hosts such as Mono and Unity unload native plugins at shutdown while TBB worker
  # threads started by the library may still run; staying loaded keeps their code mapped.
  -Wl,-z,nodelete)
set_property(TARGET cinetrack APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cinetrack.map)
cinetrack_target_defaults(cinetrack)
include(${PROJECT_SOURCE_DIR}/cmake/CinetrackInstall.cmake)
