# The shipped scenes, the scene loader, the dynamic-scene simulation and the target driver
# (samples/common), and the tracker run through each scene from start to end: label
# `scene`. Like the samples, the test reaches cinetrack through its C ABI only.
if(NOT TARGET cinetrack_samples_common)
  return()  # samples not built (CINETRACK_BUILD_SAMPLES=OFF)
endif()
add_executable(cinetrack_samples_tests scenes_test.cpp)
target_link_libraries(cinetrack_samples_tests PRIVATE cinetrack_samples_common cinetrack GTest::gtest_main)
cinetrack_target_defaults(cinetrack_samples_tests)
gtest_discover_tests(cinetrack_samples_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS scene TIMEOUT 300)
