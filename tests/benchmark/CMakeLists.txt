# Google Benchmark programs. They are built with the tests but never run by ctest:
# speed is measured, not asserted. docs/BENCHMARKS.md gives the command for each figure.
find_package(benchmark REQUIRED)
file(GLOB cinetrack_benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${cinetrack_benchmark_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE cinetrack_test_support benchmark::benchmark)
  cinetrack_target_defaults(${name})
endforeach()
