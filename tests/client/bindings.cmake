# SPDX-License-Identifier: MIT
# Hosts in other languages and the engine conversion helpers (label client). Included from
# tests/client/CMakeLists.txt:
#
#   client.c_unreal_conversion   C99 test of capi/include/cinetrack/cinetrack_unreal.h,
#                                through the real library (fine under ASan too)
#   client.python.abi            the ctypes binding mirrors cinetrack.h (functions, structs
#                                against the C compiler's layout, enums, version)
#   client.python.scene          Context/Scene: edits, rays, errors, lifetimes, logging
#   client.python.tracking       the c_tracker_host.c scenario and bad input, in Python
#   client.python.track_demo     samples/python/track_demo.py runs
#   client.csharp.tracking       the same scenario, bad input and ABI checks in C# on Mono
#   client.csharp.unity_conversion   CinetrackUnity.cs math, and a mirrored mesh through the library
#   client.csharp.no_per_frame_allocation   10,000 frames of a Unity camera's calls allocate
#                                nothing on the managed heap
#   client.library_stays_loaded  the library is linked NODELETE (managed hosts unload it)
#
# Python and C# load the release library only: their runtimes do not mix with ASan, so in
# a CINETRACK_SANITIZE build those tests are skipped (exit code 77, with the reason), as
# they are when python3, mcs or mono is missing. A skipped test says so; none passes silently.

set(_bindings_dir ${CMAKE_CURRENT_LIST_DIR})
set(_bindings_header ${PROJECT_SOURCE_DIR}/capi/include/cinetrack/cinetrack.h)
set(_bindings_skip_code 77)

# Registers a test NAME that only prints why it cannot run, and is reported as skipped.
function(cinetrack_skipped_test name reason)
  add_test(NAME ${name} COMMAND sh -c "echo 'SKIPPED: ${reason}'; exit ${_bindings_skip_code}")
  set_tests_properties(${name} PROPERTIES LABELS client SKIP_RETURN_CODE ${_bindings_skip_code})
endfunction()

# ---- C: the Unreal conversion header --------------------------------------------------
add_executable(cinetrack_c_unreal_conversion_test ${_bindings_dir}/c_unreal_conversion_test.c)
target_link_libraries(cinetrack_c_unreal_conversion_test PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_c_unreal_conversion_test)
add_test(NAME client.c_unreal_conversion COMMAND cinetrack_c_unreal_conversion_test)
set_tests_properties(client.c_unreal_conversion PROPERTIES LABELS client TIMEOUT 60)

# The C compiler's layout of every struct, which the Python and C# tests compare their
# mirrors against.
add_executable(cinetrack_abi_layout ${_bindings_dir}/python/abi_layout.c)
target_link_libraries(cinetrack_abi_layout PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_abi_layout)

# Managed hosts unload native libraries: Mono dlcloses every P/Invoke library at shutdown
# (Unity's editor and player too). libcinetrack leaves TBB worker threads running after its
# last context is gone, so unloading it unmaps libtbb under them and the host crashes on
# exit. The library must be linked with -Wl,-z,nodelete (DF_1_NODELETE) to stay mapped.
find_program(CINETRACK_READELF NAMES readelf)
mark_as_advanced(CINETRACK_READELF)
if(CINETRACK_READELF)
  add_test(NAME client.library_stays_loaded
           COMMAND sh -c "'${CINETRACK_READELF}' -d \"$1\" | grep -q NODELETE || { echo \"$1 is not marked NODELETE: link it with -Wl,-z,nodelete, or Mono/Unity hosts crash at exit when they unload it under TBB's worker threads\"; exit 1; }"
                   sh $<TARGET_FILE:cinetrack>)
  set_tests_properties(client.library_stays_loaded PROPERTIES LABELS client)
else()
  cinetrack_skipped_test(client.library_stays_loaded "readelf (binutils) not found")
endif()

set(_bindings_sanitized "")
if(CINETRACK_SANITIZE)
  set(_bindings_sanitized "the library is built with sanitizers (CINETRACK_SANITIZE); the Python and C# hosts run against the release build only")
endif()

# ---- Python (standard library only) ---------------------------------------------------
# Debian's interpreter first: a pyenv or venv python3 earlier on PATH is not what hosts use.
find_program(CINETRACK_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CINETRACK_PYTHON3)
  find_program(CINETRACK_PYTHON3 NAMES python3)
endif()
mark_as_advanced(CINETRACK_PYTHON3)

set(_python_tests abi scene tracking)
set(_python_env
  CINETRACK_LIBRARY=$<TARGET_FILE:cinetrack>
  CINETRACK_ABI_LAYOUT=$<TARGET_FILE:cinetrack_abi_layout>
  PYTHONDONTWRITEBYTECODE=1)
if(_bindings_sanitized)
  foreach(t IN LISTS _python_tests ITEMS track_demo)
    cinetrack_skipped_test(client.python.${t} "${_bindings_sanitized}")
  endforeach()
elseif(NOT CINETRACK_PYTHON3)
  foreach(t IN LISTS _python_tests ITEMS track_demo)
    cinetrack_skipped_test(client.python.${t} "python3 not found (looked in /usr/bin, then PATH)")
  endforeach()
else()
  foreach(t IN LISTS _python_tests)
    add_test(NAME client.python.${t}
             COMMAND ${CINETRACK_PYTHON3} ${_bindings_dir}/python/run_tests.py test_${t})
    set_tests_properties(client.python.${t} PROPERTIES
      LABELS client TIMEOUT 300 ENVIRONMENT "${_python_env}")
  endforeach()
  add_test(NAME client.python.track_demo
           COMMAND ${CINETRACK_PYTHON3} ${PROJECT_SOURCE_DIR}/samples/python/track_demo.py --seconds 2 --tracks 400)
  set_tests_properties(client.python.track_demo PROPERTIES
    LABELS client TIMEOUT 120 ENVIRONMENT "${_python_env}"
    PASS_REGULAR_EXPRESSION "plans [1-9][0-9]*")
endif()

# ---- C# (Mono: mcs compiles, mono runs; exactly how a Unity script P/Invokes) ---------
find_program(CINETRACK_MCS NAMES mcs)
find_program(CINETRACK_MONO NAMES mono)
mark_as_advanced(CINETRACK_MCS CINETRACK_MONO)

set(_csharp_missing "")
if(NOT CINETRACK_MCS)
  list(APPEND _csharp_missing "mcs (mono-mcs)")
endif()
if(NOT CINETRACK_MONO)
  list(APPEND _csharp_missing "mono (mono-runtime)")
endif()
list(JOIN _csharp_missing " and " _csharp_missing)

if(_bindings_sanitized)
  cinetrack_skipped_test(client.csharp.tracking "${_bindings_sanitized}")
  cinetrack_skipped_test(client.csharp.unity_conversion "${_bindings_sanitized}")
  cinetrack_skipped_test(client.csharp.no_per_frame_allocation "${_bindings_sanitized}")
elseif(_csharp_missing)
  cinetrack_skipped_test(client.csharp.tracking "${_csharp_missing} not found; install it to run the C# tests")
  cinetrack_skipped_test(client.csharp.unity_conversion "${_csharp_missing} not found; install it to run the C# tests")
  cinetrack_skipped_test(client.csharp.no_per_frame_allocation "${_csharp_missing} not found; install it to run the C# tests")
else()
  set(_cs_binding ${PROJECT_SOURCE_DIR}/capi/bindings/csharp)
  set(_cs_tests ${_bindings_dir}/csharp)
  set(_cs_out ${CMAKE_CURRENT_BINARY_DIR}/csharp)
  file(MAKE_DIRECTORY ${_cs_out})
  set(_cs_common ${_cs_binding}/Cinetrack.cs ${_cs_tests}/TestSupport.cs ${_cs_tests}/Scenario.cs)
  set(_cs_tracking_sources ${_cs_common} ${_cs_tests}/TrackingTest.cs)
  # CinetrackUnity.cs without UnityEngine (the Unity overloads sit behind UNITY_5_3_OR_NEWER);
  # The Unity sample (engines/unity/) needs UnityEngine and is not compiled here.
  set(_cs_unity_sources ${_cs_common} ${_cs_binding}/CinetrackUnity.cs ${_cs_tests}/UnityConversionTest.cs)
  add_custom_command(OUTPUT ${_cs_out}/TrackingTest.exe
    COMMAND ${CINETRACK_MCS} -nologo -warnaserror+ -out:${_cs_out}/TrackingTest.exe ${_cs_tracking_sources}
    DEPENDS ${_cs_tracking_sources} VERBATIM COMMENT "mcs TrackingTest.exe")
  add_custom_command(OUTPUT ${_cs_out}/UnityConversionTest.exe
    COMMAND ${CINETRACK_MCS} -nologo -warnaserror+ -out:${_cs_out}/UnityConversionTest.exe ${_cs_unity_sources}
    DEPENDS ${_cs_unity_sources} VERBATIM COMMENT "mcs UnityConversionTest.exe")
  # What a Unity camera does every frame, 10,000 times: no managed allocation.
  set(_cs_allocation_sources ${_cs_common} ${_cs_binding}/CinetrackUnity.cs ${_cs_tests}/AllocationTest.cs)
  add_custom_command(OUTPUT ${_cs_out}/AllocationTest.exe
    COMMAND ${CINETRACK_MCS} -nologo -warnaserror+ -out:${_cs_out}/AllocationTest.exe ${_cs_allocation_sources}
    DEPENDS ${_cs_allocation_sources} VERBATIM COMMENT "mcs AllocationTest.exe")
  add_custom_target(cinetrack_csharp_tests ALL
    DEPENDS ${_cs_out}/TrackingTest.exe ${_cs_out}/UnityConversionTest.exe ${_cs_out}/AllocationTest.exe)

  # Mono resolves [DllImport("cinetrack")] to libcinetrack.so through LD_LIBRARY_PATH.
  set(_cs_env "LD_LIBRARY_PATH=$<TARGET_FILE_DIR:cinetrack>")
  add_test(NAME client.csharp.tracking
           COMMAND ${CINETRACK_MONO} --debug ${_cs_out}/TrackingTest.exe
                   --header ${_bindings_header} --layout $<TARGET_FILE:cinetrack_abi_layout>)
  add_test(NAME client.csharp.unity_conversion
           COMMAND ${CINETRACK_MONO} --debug ${_cs_out}/UnityConversionTest.exe)
  add_test(NAME client.csharp.no_per_frame_allocation
           COMMAND ${CINETRACK_MONO} --debug ${_cs_out}/AllocationTest.exe)
  set_tests_properties(client.csharp.tracking client.csharp.unity_conversion
                       client.csharp.no_per_frame_allocation PROPERTIES
    LABELS client TIMEOUT 300 ENVIRONMENT "${_cs_env}")
endif()
