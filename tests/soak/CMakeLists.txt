# SPDX-License-Identifier: MIT
# The soak (label soak): a long run in the dynamic scene through the C ABI, in simulated
# time. ctest runs the CI form (a few simulated minutes, fewer tracks per plan);
# scripts/soak.sh runs the full two-hour form with the same program.
if(NOT TARGET cinetrack_samples_common)
  return()  # samples not built (CINETRACK_BUILD_SAMPLES=OFF)
endif()
add_executable(cinetrack_soak_tests soak_test.cpp)
target_link_libraries(cinetrack_soak_tests PRIVATE cinetrack_samples_common cinetrack GTest::gtest_main)
cinetrack_target_defaults(cinetrack_soak_tests)
gtest_discover_tests(cinetrack_soak_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS soak TIMEOUT 900)
