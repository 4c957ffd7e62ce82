# SPDX-License-Identifier: MIT
# A host project that knows cinetrack only as an installed package, exactly as an
# engine's build would: configured by tests/client/install/run_install_test.cmake with
# -DCMAKE_PREFIX_PATH=<the install prefix>.
cmake_minimum_required(VERSION 3.16)
project(cinetrack_install_client LANGUAGES C)

find_package(cinetrack 0.1 CONFIG REQUIRED)
message(STATUS "cinetrack ${cinetrack_VERSION} from ${cinetrack_DIR}")

add_executable(app main.c)
target_link_libraries(app PRIVATE cinetrack::cinetrack)
set_target_properties(app PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(app PRIVATE -Wall -Wextra -pedantic -Werror)
endif()
