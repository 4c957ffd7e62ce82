# SPDX-License-Identifier: MIT
# Hosts that drive the built shared library exactly as an engine would (label client).

add_executable(cinetrack_c_scene_host c_scene_host.c)
target_link_libraries(cinetrack_c_scene_host PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_c_scene_host)
add_test(NAME client.c_scene_host COMMAND cinetrack_c_scene_host)

add_executable(cinetrack_c_tracker_host c_tracker_host.c)
target_link_libraries(cinetrack_c_tracker_host PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_c_tracker_host)
add_test(NAME client.c_tracker_host COMMAND cinetrack_c_tracker_host)

add_executable(cinetrack_c_editor_cut_host c_editor_cut_host.c)
target_link_libraries(cinetrack_c_editor_cut_host PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_c_editor_cut_host)
add_test(NAME client.c_editor_cut_host COMMAND cinetrack_c_editor_cut_host)
add_executable(cinetrack_c_orbit_host c_orbit_host.c)
target_link_libraries(cinetrack_c_orbit_host PRIVATE cinetrack m)
cinetrack_c_host_defaults(cinetrack_c_orbit_host)
add_test(NAME client.c_orbit_host COMMAND cinetrack_c_orbit_host)

add_executable(cinetrack_c_debug_draw_host c_debug_draw_host.c)
target_link_libraries(cinetrack_c_debug_draw_host PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_c_debug_draw_host)
add_test(NAME client.c_debug_draw_host COMMAND cinetrack_c_debug_draw_host)

# The reliability contract: one ctest per case, each named after the failure it guards.
add_executable(cinetrack_c_reliability_host c_reliability_host.c)
target_link_libraries(cinetrack_c_reliability_host PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_c_reliability_host)
foreach(reliability_case huge_viewpoint_distances long_frames_sync_10 long_frames_sync_30
        long_frames_sync_60 long_frames_async_30 long_frames_async_60 frames_just_below_the_horizon
        near_singular_scales huge_config_lengths short_messages async_faster_than_real_time
        async_as_fast_as_the_host_runs effective_config set_config)
  add_test(NAME client.reliability.${reliability_case}
           COMMAND cinetrack_c_reliability_host ${reliability_case})
  set_tests_properties(client.reliability.${reliability_case} PROPERTIES LABELS client)
endforeach()

add_executable(cinetrack_c_vulkan_backend_host c_vulkan_backend_host.c)
target_link_libraries(cinetrack_c_vulkan_backend_host PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_c_vulkan_backend_host)
add_test(NAME client.c_vulkan_backend_host COMMAND cinetrack_c_vulkan_backend_host)
set_tests_properties(client.c_vulkan_backend_host PROPERTIES SKIP_RETURN_CODE 77)

add_executable(cinetrack_version_test version_test.c)
target_link_libraries(cinetrack_version_test PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_version_test)
target_compile_definitions(cinetrack_version_test PRIVATE "CINETRACK_PROJECT_VERSION=\"${PROJECT_VERSION}\"")
add_test(NAME client.version_agrees COMMAND cinetrack_version_test)

add_test(NAME client.exported_symbols
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh $<TARGET_FILE:cinetrack>
                 ${PROJECT_SOURCE_DIR}/capi/include/cinetrack/cinetrack.h)

set_tests_properties(client.c_scene_host client.c_tracker_host client.c_editor_cut_host client.c_orbit_host client.c_debug_draw_host client.c_vulkan_backend_host
                     client.version_agrees client.exported_symbols PROPERTIES LABELS client)
include(${CMAKE_CURRENT_SOURCE_DIR}/install.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/bad_input.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/bindings.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/package.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/abi.cmake)
