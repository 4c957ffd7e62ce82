# Test groups: each folder is one ctest label (unit, parity, client, scene, fuzz, soak)
# so `ctest -L <label>` runs a group alone. Every .cpp in a group folder (recursively)
# joins that group's GoogleTest executable; every TEST becomes one ctest test.
# Every project source names its license (SPDX-License-Identifier: MIT); the fix is
# scripts/add-spdx.sh, which inserts the missing lines.
add_test(NAME spdx_headers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/add-spdx.sh --check ${PROJECT_SOURCE_DIR})
set_tests_properties(spdx_headers PROPERTIES LABELS unit TIMEOUT 120)

# The Unity package's layout in git: package.json, the assembly definition, a .meta with a
# unique GUID for every file and folder (engines/unity/check_package_layout.py).
find_program(CINETRACK_LAYOUT_PYTHON3 NAMES python3)
mark_as_advanced(CINETRACK_LAYOUT_PYTHON3)
if(CINETRACK_LAYOUT_PYTHON3)
  add_test(NAME unity_package_layout
           COMMAND ${CINETRACK_LAYOUT_PYTHON3} ${PROJECT_SOURCE_DIR}/engines/unity/check_package_layout.py --source
                   ${PROJECT_SOURCE_DIR}/engines/unity/com.cinetrack.camera ${PROJECT_VERSION})
  set_tests_properties(unity_package_layout PROPERTIES LABELS unit TIMEOUT 60)
else()
  add_test(NAME unity_package_layout COMMAND sh -c "echo 'SKIPPED: python3 not found'; exit 77")
  set_tests_properties(unity_package_layout PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
endif()

if(NOT CINETRACK_WITH_EMBREE)
  # Embree is the reference every test checks against or runs on.
  message(WARNING "cinetrack: the tests need the Embree backend (CINETRACK_WITH_EMBREE=ON); not building them")
  return()
endif()

find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE cinetrack_test_support_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(cinetrack_test_support STATIC ${cinetrack_test_support_sources})
target_link_libraries(cinetrack_test_support PUBLIC cinetrack_sdk GTest::gtest)
if(CINETRACK_WITH_EMBREE)
  target_link_libraries(cinetrack_test_support PUBLIC cinetrack_embree)
  target_compile_definitions(cinetrack_test_support PUBLIC CINETRACK_HAS_EMBREE=1)
endif()
if(CINETRACK_WITH_VULKAN)
  target_link_libraries(cinetrack_test_support PUBLIC cinetrack_vulkan)
endif()
cinetrack_target_defaults(cinetrack_test_support)

function(cinetrack_test_group label)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target cinetrack_${label}_tests)
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE cinetrack_test_support GTest::gtest_main ${ARGN})
  cinetrack_target_defaults(${target})
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${label})
endfunction()

cinetrack_test_group(unit)
# The unit tests compare files of the source tree (docs/CONFIG.md's key table, the config
# schema) with what the code makes.
target_compile_definitions(cinetrack_unit_tests PRIVATE CINETRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The JSON Schema against the parser over the config fuzz corpus and the docs' examples.
add_executable(cinetrack_config_check config/config_check.cpp)
target_link_libraries(cinetrack_config_check PRIVATE cinetrack_sdk)
cinetrack_target_defaults(cinetrack_config_check)
if(EXISTS /usr/bin/python3)
  add_test(NAME unit.config_schema
           COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/config/config_schema_test.py
                   $<TARGET_FILE:cinetrack_config_check>
                   ${PROJECT_SOURCE_DIR}/docs/cinetrack-config.schema.json
                   ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/config ${PROJECT_SOURCE_DIR}/docs/CONFIG.md)
  set_tests_properties(unit.config_schema PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
# The Vulkan evaluator's parity tests load the shipped scenes with the samples' loader.
set(cinetrack_parity_extra_libraries "")
if(TARGET cinetrack_samples_common)
  set(cinetrack_parity_extra_libraries cinetrack_samples_common)
endif()
cinetrack_test_group(parity ${cinetrack_parity_extra_libraries})
cinetrack_test_group(scene)
if(CINETRACK_WITH_EMBREE)
  add_subdirectory(client)
endif()

if(CINETRACK_BUILD_BENCHMARKS)
  add_subdirectory(benchmark)
endif()
add_subdirectory(samples)
# Reliability: fuzz targets and their regression replays, the soak, the concurrency and
# fault tests.
add_subdirectory(fuzz)
add_subdirectory(soak)
add_subdirectory(concurrency)
add_subdirectory(faults)
