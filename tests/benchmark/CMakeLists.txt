# SPDX-License-Identifier: MIT
# Google Benchmark programs. They are built with the tests but never run by ctest:
# speed is measured, not asserted. scripts/benchmark.sh runs them all and
# docs/BENCHMARKS.md gives the command for each figure.
find_package(benchmark REQUIRED)
file(GLOB cinetrack_benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${cinetrack_benchmark_sources})
  get_filename_component(name ${source} NAME_WE)
  if(name STREQUAL "scene_plan_benchmark" AND NOT TARGET cinetrack_samples_common)
    continue()  # loads the shipped scenes with the samples' loader
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE cinetrack_test_support benchmark::benchmark)
  if(name STREQUAL "scene_plan_benchmark")
    target_link_libraries(${name} PRIVATE cinetrack_samples_common)
  endif()
  cinetrack_target_defaults(${name})
endforeach()
