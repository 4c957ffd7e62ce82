# Build options. A backend is on by default when its dependency is found; asking for it
# explicitly (ON) when the dependency is missing is an error rather than a silent skip.
# (The Vulkan ray-tracing backend joins here with its own option when it lands.)

find_package(embree 3.13 QUIET)
set(_embree_default OFF)
if(embree_FOUND)
  set(_embree_default ON)
endif()
option(CINETRACK_WITH_EMBREE "Build the Embree CPU ray backend" ${_embree_default})
if(CINETRACK_WITH_EMBREE AND NOT embree_FOUND)
  find_package(embree 3.13 REQUIRED)
endif()

option(CINETRACK_BUILD_TESTS "Build the tests" ON)
option(CINETRACK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CINETRACK_BUILD_SAMPLES "Build the samples (demo, runner)" ON)
option(CINETRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(NOT CINETRACK_WITH_EMBREE)
  message(WARNING "cinetrack: building without Embree, the reference CPU backend")
endif()

if(CINETRACK_SANITIZE)
  # Applied to everything, third-party headers included, so that ODR and container
  # overflow checks see one consistent build.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings every target of ours compiles with; third-party code is included as SYSTEM.
function(cinetrack_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(CINETRACK_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
option(CINETRACK_WERROR "Treat warnings as errors" OFF)
