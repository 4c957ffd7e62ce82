# Samples use the product only through its C ABI.
add_executable(cinetrack_ray_demo demo/ray_demo.c)
target_link_libraries(cinetrack_ray_demo PRIVATE cinetrack m)
target_compile_options(cinetrack_ray_demo PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(cinetrack_ray_demo PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
