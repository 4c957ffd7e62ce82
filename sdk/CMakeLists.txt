# SPDX-License-Identifier: MIT
# The core. Every subsystem folder's sources join one static library; its headers are
# included by path from the project root ("sdk/scene/Scene.h").
file(GLOB_RECURSE cinetrack_sdk_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(cinetrack_sdk STATIC ${cinetrack_sdk_sources})
target_include_directories(cinetrack_sdk PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cinetrack_sdk PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb
                                            Threads::Threads)
# Bullet (the physics predictor) stays private: no public header includes it. CMake's
# FindBullet module gives absolute paths; SoftBody is not needed.
find_package(Bullet REQUIRED)
target_include_directories(cinetrack_sdk SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(cinetrack_sdk PRIVATE ${BULLET_DYNAMICS_LIBRARY} ${BULLET_COLLISION_LIBRARY}
                                            ${BULLET_MATH_LIBRARY})
if(CINETRACK_RAY_CHECKS)
  target_compile_definitions(cinetrack_sdk PRIVATE CINETRACK_RAY_CHECKS=1)
endif()
cinetrack_target_defaults(cinetrack_sdk)
