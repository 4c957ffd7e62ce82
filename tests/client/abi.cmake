# SPDX-License-Identifier: MIT
# The ABI check (label client), with libabigail (capi/abi/):
#   client.abi.compatible          the built library against the newest committed baseline
#                                  of its major version: only appended ct_* functions and
#                                  struct members appended at the end may differ
#   client.abi.check_catches_changes   the check itself, on scratch libraries built from
#                                  patched copies of the header (fields swapped, a member
#                                  or a function removed: fail; appends: pass)
# Included from tests/client/CMakeLists.txt.

find_program(CINETRACK_ABIDIFF NAMES abidiff)
find_program(CINETRACK_ABIDW NAMES abidw)
mark_as_advanced(CINETRACK_ABIDIFF CINETRACK_ABIDW)

file(GLOB _abi_baselines ${PROJECT_SOURCE_DIR}/capi/abi/cinetrack-${PROJECT_VERSION_MAJOR}.*.abi)
list(SORT _abi_baselines COMPARE NATURAL)
list(POP_BACK _abi_baselines _abi_baseline)

if(NOT CINETRACK_ABIDIFF OR NOT CINETRACK_ABIDW)
  cinetrack_skipped_test(client.abi.compatible "abidiff/abidw (abigail-tools) not found; scripts/setup-deps.sh installs them")
  cinetrack_skipped_test(client.abi.check_catches_changes "abidiff/abidw (abigail-tools) not found; scripts/setup-deps.sh installs them")
else()
  if(NOT CINETRACK_ABI_DEBUG_INFO)
    cinetrack_skipped_test(client.abi.compatible "built with CINETRACK_ABI_DEBUG_INFO=OFF: the library describes no struct layout")
  elseif(NOT _abi_baseline)
    cinetrack_skipped_test(client.abi.compatible "no baseline capi/abi/cinetrack-${PROJECT_VERSION_MAJOR}.*.abi: the first release of a major version makes one with scripts/abi-baseline.sh")
  else()
    add_test(NAME client.abi.compatible
             COMMAND bash ${PROJECT_SOURCE_DIR}/capi/abi/abi.sh check ${_abi_baseline} $<TARGET_FILE:cinetrack>
                     ${PROJECT_SOURCE_DIR}/capi/include/cinetrack)
    set_tests_properties(client.abi.compatible PROPERTIES LABELS client TIMEOUT 120)
  endif()
  if(CINETRACK_PYTHON3)
    add_test(NAME client.abi.check_catches_changes
             COMMAND bash ${PROJECT_SOURCE_DIR}/capi/abi/abi-selftest.sh ${PROJECT_SOURCE_DIR}/capi/include/cinetrack
                     ${CMAKE_C_COMPILER})
    set_tests_properties(client.abi.check_catches_changes PROPERTIES LABELS client TIMEOUT 300)
  else()
    cinetrack_skipped_test(client.abi.check_catches_changes "python3 not found (it patches the scratch headers)")
  endif()
endif()
unset(_abi_baselines)
unset(_abi_baseline)
