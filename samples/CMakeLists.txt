# SPDX-License-Identifier: MIT
# Samples use the product only through its C ABI.
add_executable(cinetrack_ray_demo demo/ray_demo.c)
target_link_libraries(cinetrack_ray_demo PRIVATE cinetrack)
cinetrack_c_host_defaults(cinetrack_ray_demo)

# What the sample programs and the evaluation share: the scene loader, primitive and file meshes,
# the target driver, the dynamic-scene simulation and an independent point-in-mesh test.
# Like every sample it reaches the product through the C ABI only (the cinetrack shared
# library, never cinetrack_sdk); Bullet here is the sample's own, for the dynamic scene.
find_package(Bullet REQUIRED)
# Scene meshes in the formats levels are exported in (glTF, FBX, OBJ).
find_package(assimp REQUIRED)
add_library(cinetrack_samples_common STATIC
  common/DynamicSimulation.cpp
  common/FallingBoxSpawner.cpp
  common/MeshData.cpp
  common/MeshFile.cpp
  common/PathMover.cpp
  common/PointInMesh.cpp
  common/PrimitiveMeshes.cpp
  common/SceneGeometry.cpp
  common/SceneLoader.cpp
  common/TargetDriver.cpp)
target_include_directories(cinetrack_samples_common PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cinetrack_samples_common SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(cinetrack_samples_common
  PUBLIC cinetrack Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json assimp::assimp ${BULLET_DYNAMICS_LIBRARY} ${BULLET_COLLISION_LIBRARY}
          ${BULLET_MATH_LIBRARY})
# The scene files, for programs and tests that want the shipped ones.
target_compile_definitions(cinetrack_samples_common PUBLIC
  CINETRACK_SAMPLE_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenes")
cinetrack_target_defaults(cinetrack_samples_common)

# A CPU renderer of what the camera sees, for the evaluation's frames and the demo. It has
# its own Embree scene (the sample's view of the world, not the product's ray backend) and
# writes PNGs through libpng.
find_package(embree 3.13 QUIET)
find_package(PNG QUIET)
if(TARGET embree AND PNG_FOUND)
  add_library(cinetrack_samples_render STATIC render/SceneRenderer.cpp render/DebugOverlay.cpp)
  target_link_libraries(cinetrack_samples_render
    PUBLIC cinetrack_samples_common
    PRIVATE embree PNG::PNG TBB::tbb)
  cinetrack_target_defaults(cinetrack_samples_render)
  # One still of a scene file from a given camera.
  add_executable(cinetrack_render_scene render/render_scene.cpp)
  target_link_libraries(cinetrack_render_scene PRIVATE cinetrack_samples_render)
  cinetrack_target_defaults(cinetrack_render_scene)
else()
  message(WARNING "cinetrack: samples/render needs Embree 3.13 and libpng; not building it")
endif()

# The evaluation runner cinetrack_evaluate and the camera systems it compares.
add_subdirectory(evaluation)
