# SPDX-License-Identifier: MIT
# The Godot 3 addon: a GDNative glue library over the C ABI, staged with the addon's
# GDScript into a Godot project under the build tree, and the engine tests (label engine)
# that run that project headless.
#
# CINETRACK_WITH_GODOT follows the GDNative headers: ON when the generated
# gdnative_api_struct.gen.h is found (scripts/godot-headers.sh puts it in .cache/godot),
# else OFF with a message. Passing -DCINETRACK_WITH_GODOT=ON without the headers is an
# error.
set(CINETRACK_GODOT_HEADERS "${PROJECT_SOURCE_DIR}/.cache/godot/include" CACHE PATH
    "Godot 3 GDNative headers with the generated gdnative_api_struct.gen.h")
set(_godot_found OFF)
if(EXISTS "${CINETRACK_GODOT_HEADERS}/gdnative_api_struct.gen.h")
  set(_godot_found ON)
endif()
if(NOT DEFINED CINETRACK_WITH_GODOT)
  set(CINETRACK_WITH_GODOT ${_godot_found})
endif()
if(CINETRACK_WITH_GODOT AND NOT _godot_found)
  message(FATAL_ERROR "cinetrack: CINETRACK_WITH_GODOT=ON needs the GDNative headers in "
                      "CINETRACK_GODOT_HEADERS; run scripts/godot-headers.sh")
endif()
if(NOT CINETRACK_WITH_GODOT)
  message(STATUS "cinetrack: no Godot GDNative headers in ${CINETRACK_GODOT_HEADERS} "
                 "(scripts/godot-headers.sh); CINETRACK_WITH_GODOT=OFF, no Godot addon")
  return()
endif()
message(STATUS "cinetrack: CINETRACK_WITH_GODOT=ON (headers in ${CINETRACK_GODOT_HEADERS})")

set(godot_project "${CMAKE_CURRENT_BINARY_DIR}/project")
set(godot_addon "${godot_project}/addons/cinetrack")
set(godot_addon_bin "${godot_addon}/bin")

# The project's sources, copied on every build (cheap) so that edited GDScript and levels
# reach the staged project without a reconfigure. The .gdnlib is left to the addon's
# staging below, which lists the bundled libraries in it.
file(GLOB godot_addon_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/addons/cinetrack/*)
list(FILTER godot_addon_sources EXCLUDE REGEX "[.]gdnlib$")
add_custom_target(cinetrack_godot_project ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/project.godot ${godot_project}/project.godot
  COMMAND ${CMAKE_COMMAND} -E make_directory ${godot_addon}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${godot_addon_sources} ${godot_addon}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/tests ${godot_project}/tests
  COMMENT "Staging the Godot project in ${godot_project}")

add_library(cinetrack_godot MODULE glue/cinetrack_godot.c)
target_include_directories(cinetrack_godot SYSTEM PRIVATE ${CINETRACK_GODOT_HEADERS})
target_link_libraries(cinetrack_godot PRIVATE cinetrack m)
# The addon's bin/ holds libcinetrack beside the glue: $ORIGIN finds it there.
set_target_properties(cinetrack_godot PROPERTIES
  C_STANDARD 99 C_EXTENSIONS OFF PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${godot_addon_bin}
  BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN" BUILD_WITH_INSTALL_RPATH ON)
target_link_options(cinetrack_godot PRIVATE -Wl,--enable-new-dtags)
cinetrack_target_defaults(cinetrack_godot)
add_dependencies(cinetrack_godot cinetrack_godot_project)

# The addon folder made self-contained (stage_addon.sh): libcinetrack and the libraries it
# needs in bin/, their licenses, and the .gdnlib listing them. Redone when the library,
# the glue or what the staging copies changes.
add_custom_command(OUTPUT ${godot_addon}/cinetrack.gdnlib
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/addons/cinetrack/cinetrack.gdnlib ${godot_addon}/cinetrack.gdnlib
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stage_addon.sh ${godot_addon} $<TARGET_FILE:cinetrack> ${PROJECT_SOURCE_DIR}
  DEPENDS cinetrack cinetrack_godot
          ${CMAKE_CURRENT_SOURCE_DIR}/addons/cinetrack/cinetrack.gdnlib
          ${CMAKE_CURRENT_SOURCE_DIR}/stage_addon.sh
          ${PROJECT_SOURCE_DIR}/scripts/gather-libs.sh
          ${PROJECT_SOURCE_DIR}/scripts/gather-licenses.sh
          ${PROJECT_SOURCE_DIR}/LICENSE
          ${PROJECT_SOURCE_DIR}/THIRD_PARTY_NOTICES.md
  COMMENT "Bundling libcinetrack and its libraries into the addon's bin/"
  VERBATIM)
add_custom_target(cinetrack_godot_addon ALL DEPENDS ${godot_addon}/cinetrack.gdnlib)

include(GodotEngineTests.cmake)
