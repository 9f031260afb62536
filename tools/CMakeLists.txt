# SPDX-License-Identifier: MIT
# The command line lives in a library so that the tests drive it exactly as a user does.
add_library(bp2d_cli STATIC cli.cpp)
target_link_libraries(bp2d_cli PUBLIC bp2d_engine)

add_executable(bp2d bp2d.cpp)
target_link_libraries(bp2d PRIVATE bp2d_cli)
set_target_properties(bp2d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
