# SPDX-License-Identifier: MIT
# The renderer's tests; include()d from tests/CMakeLists.txt.
include(GoogleTest)
add_executable(render_test ${CMAKE_CURRENT_LIST_DIR}/render_test.cpp)
target_link_libraries(render_test PRIVATE bp2d_render GTest::gtest_main)
gtest_discover_tests(render_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
add_executable(render_hostile_test ${CMAKE_CURRENT_LIST_DIR}/render_hostile_test.cpp)
target_link_libraries(render_hostile_test PRIVATE bp2d_render GTest::gtest_main)
gtest_discover_tests(render_hostile_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
