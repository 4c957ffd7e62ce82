# SPDX-License-Identifier: MIT
# Fuzz targets (label fuzz). Each <name>_fuzz.cpp defines LLVMFuzzerTestOneInput and is
# built two ways:
#   - always: cinetrack_fuzz_replay_<name>, the target with a small driver (replay_main.cpp)
#     that feeds it every file of corpus/<name>/ and regressions/<name>/; a ctest test, so
#     the release and ASan+UBSan builds replay every input ever kept.
#   - with CINETRACK_FUZZ=ON (clang): cinetrack_fuzz_<name>, the libFuzzer program.
#
# The libFuzzer programs link the C ABI as static objects (the same sources and libraries
# as the shared library): a clang-sanitized shared library would need the sanitizer
# runtimes as shared libraries, which the version script's --no-undefined refuses.

set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})

function(cinetrack_fuzz_replay name)
  set(target cinetrack_fuzz_replay_${name})
  add_executable(${target} ${name}_fuzz.cpp replay_main.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARGN})
  cinetrack_target_defaults(${target})
  add_test(NAME fuzz.${name}.replay
           COMMAND ${target} ${fuzz_dir}/corpus/${name} ${fuzz_dir}/regressions/${name})
  set_tests_properties(fuzz.${name}.replay PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

cinetrack_fuzz_replay(config cinetrack_sdk)
cinetrack_fuzz_replay(call_sequence cinetrack nlohmann_json::nlohmann_json)
target_sources(cinetrack_fuzz_replay_call_sequence PRIVATE c_enum_arguments.c)
if(TARGET cinetrack_samples_common)
  cinetrack_fuzz_replay(scene_loader cinetrack_samples_common)
endif()

# A static copy of a library target: its own sources, definitions and libraries, read
# from the target so that a backend added there is picked up here (replace_from names a
# linked library to swap for replace_to). The fuzz programs and the device-loss test
# (tests/faults) link the C ABI this way.
function(cinetrack_static_copy original copy source_dir replace_from replace_to)
  get_target_property(sources ${original} SOURCES)
  get_target_property(libraries ${original} LINK_LIBRARIES)
  get_target_property(definitions ${original} COMPILE_DEFINITIONS)
  get_target_property(includes ${original} INCLUDE_DIRECTORIES)
  list(TRANSFORM sources PREPEND ${source_dir}/ REGEX "^[^/]")
  add_library(${copy} STATIC ${sources})
  if(libraries)
    if(replace_from)
      list(TRANSFORM libraries REPLACE "^${replace_from}$" ${replace_to})
    endif()
    target_link_libraries(${copy} PUBLIC ${libraries})
  endif()
  if(definitions)
    target_compile_definitions(${copy} PRIVATE ${definitions})
  endif()
  target_include_directories(${copy} PUBLIC ${PROJECT_SOURCE_DIR}/capi/include ${PROJECT_SOURCE_DIR})
  # Third-party include folders (Bullet's) come along as system ones, as in the original.
  target_include_directories(${copy} SYSTEM PRIVATE ${includes})
endfunction()

if(NOT CINETRACK_FUZZ)
  return()
endif()

cinetrack_static_copy(cinetrack cinetrack_fuzz_capi ${PROJECT_SOURCE_DIR}/capi "" "")
if(TARGET cinetrack_samples_common)
  # The samples' imported targets are theirs alone: the copy finds them again.
  find_package(assimp REQUIRED)
  cinetrack_static_copy(cinetrack_samples_common cinetrack_fuzz_samples_common
                        ${PROJECT_SOURCE_DIR}/samples cinetrack cinetrack_fuzz_capi)
  get_target_property(scene_dir_definitions cinetrack_samples_common INTERFACE_COMPILE_DEFINITIONS)
  target_compile_definitions(cinetrack_fuzz_samples_common PUBLIC ${scene_dir_definitions})
endif()

function(cinetrack_fuzz_target name)
  set(target cinetrack_fuzz_${name})
  add_executable(${target} ${name}_fuzz.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARGN})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  cinetrack_target_defaults(${target})
endfunction()

cinetrack_fuzz_target(config cinetrack_sdk)
cinetrack_fuzz_target(call_sequence cinetrack_fuzz_capi nlohmann_json::nlohmann_json)
target_sources(cinetrack_fuzz_call_sequence PRIVATE c_enum_arguments.c)
if(TARGET cinetrack_fuzz_samples_common)
  cinetrack_fuzz_target(scene_loader cinetrack_fuzz_samples_common)
endif()
