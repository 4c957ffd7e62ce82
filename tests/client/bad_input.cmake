# SPDX-License-Identifier: MIT
# The bad-input test of the whole C ABI (label client): every ct_* function with NULL,
# NaN/inf, bad ids, bad counts, bad JSON and bad struct_size, through the real shared
# library. Included from tests/client/CMakeLists.txt.
find_package(Threads REQUIRED)
add_executable(cinetrack_c_bad_input_test c_bad_input_test.c)
target_link_libraries(cinetrack_c_bad_input_test PRIVATE cinetrack Threads::Threads)
cinetrack_c_host_defaults(cinetrack_c_bad_input_test)
set_target_properties(cinetrack_c_bad_input_test PROPERTIES C_STANDARD_REQUIRED ON)
add_test(NAME client.c_bad_input COMMAND cinetrack_c_bad_input_test)
set_tests_properties(client.c_bad_input PROPERTIES LABELS client TIMEOUT 300)
