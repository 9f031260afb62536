# SPDX-License-Identifier: MIT
# The command line lives in a library so that the tests drive it exactly as a user does.
add_library(bp2d_cli STATIC cli.cpp calibrate.cpp sweep.cpp)
target_link_libraries(bp2d_cli PUBLIC bp2d_engine)
# where `bp2d sweep` finds the Python package that draws its plots when it is not installed
target_compile_definitions(bp2d_cli PRIVATE BP2D_PYTHON_DIR="${PROJECT_SOURCE_DIR}/tools/python")
if(TARGET bp2d_render)
  target_link_libraries(bp2d_cli PUBLIC bp2d_render)
  target_compile_definitions(bp2d_cli PUBLIC BP2D_HAVE_RENDER=1)
endif()

add_executable(bp2d bp2d.cpp)
target_link_libraries(bp2d PRIVATE bp2d_cli)
set_target_properties(bp2d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
