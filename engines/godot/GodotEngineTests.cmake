# SPDX-License-Identifier: MIT
# The engine tests (ctest label engine): the staged project run headless in godot3-server.
#   engine.<level>.<camera>  each of the three levels with each of the three cameras, 30 s
#                            of simulated time; the CSVs land in ${godot_results}
#   engine.winding           a ray from outside a Godot box reads OCCLUDED, from inside COLLIDED
#   engine.bodies            a RigidBody and a KinematicBody followed as DYNAMIC instances
#   engine.shapes            a PlaneShape and a HeightMapShape read with the right winding,
#                            the height map where Godot's own physics has it
#   engine.probe_crosscheck  the corridor's cinetrack run replayed through the evaluation
#                            runner's probe on the level's triangles: >= 99 % of rays agree
#   engine.copied_addon      the staged addon folder copied alone into a fresh project and
#                            a level played there: its libraries all come from its bin/
# Without godot3-server they are skipped (exit 77) unless CI=true, when they fail.
if(NOT CINETRACK_BUILD_TESTS OR NOT TARGET cinetrack_evaluation)
  return()
endif()
set(godot_run ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_godot.sh)
set(godot_results ${CMAKE_CURRENT_BINARY_DIR}/results)
file(MAKE_DIRECTORY ${godot_results})

add_executable(cinetrack_godot_probe_crosscheck tests/probe_crosscheck.cpp)
target_link_libraries(cinetrack_godot_probe_crosscheck PRIVATE cinetrack_evaluation)
cinetrack_target_defaults(cinetrack_godot_probe_crosscheck)

foreach(level corridor pillars bridge)
  foreach(camera cinetrack spring_arm clipped)
    set(name engine.${level}.${camera})
    set(extra "")
    if(level STREQUAL corridor AND camera STREQUAL cinetrack)
      set(extra --triangles ${godot_results}/corridor.triangles.txt)
    endif()
    add_test(NAME ${name}
      COMMAND ${godot_run} ${godot_project} run.gd --level ${level} --camera ${camera}
              --seconds 30 --csv ${godot_results}/${level}.${camera}.csv ${extra})
    set_tests_properties(${name} PROPERTIES LABELS engine SKIP_RETURN_CODE 77 TIMEOUT 300)
  endforeach()
endforeach()
set_tests_properties(engine.corridor.cinetrack PROPERTIES FIXTURES_SETUP godot_corridor_run)

foreach(check winding bodies shapes)
  add_test(NAME engine.${check} COMMAND ${godot_run} ${godot_project} ${check}.gd)
  set_tests_properties(engine.${check} PROPERTIES LABELS engine SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

add_test(NAME engine.copied_addon
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_copied_addon.sh ${godot_project} corridor)
set_tests_properties(engine.copied_addon PROPERTIES LABELS engine SKIP_RETURN_CODE 77 TIMEOUT 300)

# Skipped with the run it replays: the fixture's failure or skip carries over.
add_test(NAME engine.probe_crosscheck
  COMMAND ${CMAKE_COMMAND} -E env bash -c
          "test -s '${godot_results}/corridor.triangles.txt' || { echo 'probe_crosscheck: no corridor run to replay (engine.corridor.cinetrack skipped?)'; [ \"$CI\" = true ] && exit 1; exit 77; }; exec '$<TARGET_FILE:cinetrack_godot_probe_crosscheck>' --triangles '${godot_results}/corridor.triangles.txt' --csv '${godot_results}/corridor.cinetrack.csv'")
set_tests_properties(engine.probe_crosscheck PROPERTIES LABELS engine SKIP_RETURN_CODE 77 TIMEOUT 120
                     FIXTURES_REQUIRED godot_corridor_run)
