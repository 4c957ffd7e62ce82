# SPDX-License-Identifier: MIT
# The C ABI's threading rules from a host's side: label client, because it is a host of
# the shared library like the other client tests (it runs in seconds, in every build);
# scripts/test.sh --with-tsan builds only this program and its libraries with
# ThreadSanitizer and runs it.
add_executable(cinetrack_concurrency_tests concurrency_test.cpp)
# TBB only to keep its work off worker threads under ThreadSanitizer (see the test).
target_link_libraries(cinetrack_concurrency_tests PRIVATE cinetrack GTest::gtest_main Threads::Threads TBB::tbb)
cinetrack_target_defaults(cinetrack_concurrency_tests)
gtest_discover_tests(cinetrack_concurrency_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS client TIMEOUT 600)
