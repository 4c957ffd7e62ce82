# SPDX-License-Identifier: MIT
add_library(cinetrack_embree STATIC EmbreeRayBackend.cpp EmbreeRaySnapshot.cpp)
target_link_libraries(cinetrack_embree PUBLIC cinetrack_sdk PRIVATE embree TBB::tbb)
cinetrack_target_defaults(cinetrack_embree)
