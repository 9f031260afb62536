# SPDX-License-Identifier: MIT
# The renderer's tests; include()d from tests/CMakeLists.txt.
include(GoogleTest)
add_executable(render_test ${CMAKE_CURRENT_LIST_DIR}/render_test.cpp)
target_link_libraries(render_test PRIVATE bp2d_render GTest::gtest_main)
gtest_discover_tests(render_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
add_executable(render_hostile_test ${CMAKE_CURRENT_LIST_DIR}/render_hostile_test.cpp)
target_link_libraries(render_hostile_test PRIVATE bp2d_render GTest::gtest_main)
gtest_discover_tests(render_hostile_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
# meso-structured runs: hand-made ones, and short real runs of the meso cases through the CLI
add_executable(render_meso_test ${CMAKE_CURRENT_LIST_DIR}/render_meso_test.cpp)
target_link_libraries(render_meso_test PRIVATE bp2d_cli GTest::gtest_main)
target_compile_definitions(render_meso_test PRIVATE BP2D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(render_meso_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
# the acoustic emission: magnitude_frequency.png and the events on the frames, on real cube runs
add_executable(render_events_test ${CMAKE_CURRENT_LIST_DIR}/render_events_test.cpp)
target_link_libraries(render_events_test PRIVATE bp2d_cli GTest::gtest_main)
target_compile_definitions(render_events_test PRIVATE BP2D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(render_events_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
# the stages from the curve, the load's mark snapshots, the arrows' scale, the video's length
add_executable(render_stages_test ${CMAKE_CURRENT_LIST_DIR}/render_stages_test.cpp)
target_link_libraries(render_stages_test PRIVATE bp2d_cli GTest::gtest_main)
target_compile_definitions(render_stages_test PRIVATE BP2D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(render_stages_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
