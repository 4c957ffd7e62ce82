# SPDX-License-Identifier: MIT
# Faults a host can meet, through the C ABI (label client: a host of the shared library
# like the other client tests): the scene memory limit, reports at context destroy, the
# backend choice and its fallbacks.
add_executable(cinetrack_fault_tests faults_test.cpp)
target_link_libraries(cinetrack_fault_tests PRIVATE cinetrack GTest::gtest_main)
# The repository root, for tests/faults/FaultTestSupport.h; the test still reaches the
# library through cinetrack.h alone.
target_include_directories(cinetrack_fault_tests PRIVATE ${PROJECT_SOURCE_DIR})
cinetrack_target_defaults(cinetrack_fault_tests)
gtest_discover_tests(cinetrack_fault_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS client TIMEOUT 300)

# An unusable Vulkan, on every machine: a process of its own whose main() points the
# Vulkan loader at a driver manifest that does not exist before anything loads Vulkan.
add_executable(cinetrack_no_vulkan_driver_tests no_vulkan_driver_test.cpp)
target_link_libraries(cinetrack_no_vulkan_driver_tests PRIVATE cinetrack GTest::gtest)
target_include_directories(cinetrack_no_vulkan_driver_tests PRIVATE ${PROJECT_SOURCE_DIR})
cinetrack_target_defaults(cinetrack_no_vulkan_driver_tests)
gtest_discover_tests(cinetrack_no_vulkan_driver_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS client TIMEOUT 120)

# Device loss and device sharing need the Vulkan context behind a scene, which the
# shared library hides: this program links the C ABI as static objects (cinetrack_static_copy, defined in
# tests/fuzz) to reach VulkanContext's fault-injection hook.
if(TARGET cinetrack_vulkan)
  cinetrack_static_copy(cinetrack cinetrack_faults_capi ${PROJECT_SOURCE_DIR}/capi "" "")
  add_executable(cinetrack_device_loss_tests device_loss_test.cpp vulkan_device_sharing_test.cpp)
  target_link_libraries(cinetrack_device_loss_tests PRIVATE cinetrack_faults_capi GTest::gtest_main)
  cinetrack_target_defaults(cinetrack_device_loss_tests)
  gtest_discover_tests(cinetrack_device_loss_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS client TIMEOUT 300)
endif()
