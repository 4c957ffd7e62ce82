# SPDX-License-Identifier: MIT
# The shipped scenes, the scene loader, the dynamic-scene simulation and the target driver
# (samples/common): label `scene`. Like the samples, the test reaches cinetrack through
# its C ABI only.
if(NOT TARGET cinetrack_samples_common)
  return()  # samples not built (CINETRACK_BUILD_SAMPLES=OFF)
endif()
add_executable(cinetrack_samples_tests scenes_test.cpp)
# assimp's exporter writes the FBX and GLB files the mesh reader is tested on.
find_package(assimp REQUIRED)
target_link_libraries(cinetrack_samples_tests PRIVATE cinetrack_samples_common cinetrack assimp::assimp
                      GTest::gtest_main)
cinetrack_target_defaults(cinetrack_samples_tests)
gtest_discover_tests(cinetrack_samples_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS scene TIMEOUT 300)

# Each shipped scene played once in sync mode from start to end, checked three ways on
# that run: its poses frame by frame against the hashes recorded in recordings/ (a
# refactoring of the tracker keeps them bit-identical), the shown camera never closer
# than its radius to a static triangle (by brute force), and a sane run (finite, never
# inside static geometry, plans all along, the driver arrived). The point-camera runs
# replay their hashes alone. Label `scene`.
add_executable(cinetrack_sync_runs_tests sync_runs_test.cpp)
# The SDK (static) for its closest-point routine only; the runs go through the C ABI.
target_link_libraries(cinetrack_sync_runs_tests PRIVATE cinetrack_samples_common cinetrack cinetrack_sdk
                                                        GTest::gtest_main)
target_compile_definitions(cinetrack_sync_runs_tests PRIVATE
  CINETRACK_RECORDINGS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/recordings")
cinetrack_target_defaults(cinetrack_sync_runs_tests)
# A whole scene of 2400-track plans: 1 to 4 minutes in release on 2 shared cores, several
# times that in the ASan tier.
gtest_discover_tests(cinetrack_sync_runs_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS scene TIMEOUT 900)

# The samples' renderer (samples/render), label `scene` too.
if(TARGET cinetrack_samples_render)
  find_package(PNG REQUIRED)
  add_executable(cinetrack_render_tests render_test.cpp debug_overlay_test.cpp)
  target_link_libraries(cinetrack_render_tests PRIVATE cinetrack_samples_render PNG::PNG GTest::gtest_main)
  cinetrack_target_defaults(cinetrack_render_tests)
  gtest_discover_tests(cinetrack_render_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS scene)
endif()

# The evaluation runner (samples/evaluation): its queries, probe, metrics, camera systems,
# a few seconds of a scene with each, and the command line. Label `scene`.
if(TARGET cinetrack_evaluation)
  add_executable(cinetrack_evaluation_tests evaluation_test.cpp)
  target_link_libraries(cinetrack_evaluation_tests PRIVATE cinetrack_evaluation GTest::gtest_main)
  target_compile_definitions(cinetrack_evaluation_tests PRIVATE
    CINETRACK_EVALUATE_PATH="$<TARGET_FILE:cinetrack_evaluate>")
  add_dependencies(cinetrack_evaluation_tests cinetrack_evaluate)
  cinetrack_target_defaults(cinetrack_evaluation_tests)
  gtest_discover_tests(cinetrack_evaluation_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS scene TIMEOUT 120)
endif()

# The evaluation's plots and docs/RESULTS.md generator (samples/evaluation/plots) on a
# small synthetic results tree; Debian's interpreter, which has numpy and matplotlib.
if(EXISTS /usr/bin/python3)
  add_test(NAME scene.plots_smoke COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/plots_smoke_test.py)
  set_tests_properties(scene.plots_smoke PROPERTIES LABELS scene SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
