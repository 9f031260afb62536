# SPDX-License-Identifier: MIT
# The command line lives in a library so that the tests drive it exactly as a user does.
add_library(bp2d_cli STATIC cli.cpp calibrate.cpp sweep.cpp)
target_link_libraries(bp2d_cli PUBLIC bp2d_engine)
# Where `bp2d sweep` finds the Python package that draws its plots, from the executable and
# without a source path compiled in (app/sweep.cpp, python_package_dir): installed, at
# BP2D_INSTALL_PYTHONDIR relative to bin/; in the build tree, at the folder that the file
# bp2d-python-path beside the binary names (written below).
file(RELATIVE_PATH bp2d_python_from_bin /bp2d-prefix/${CMAKE_INSTALL_BINDIR} /bp2d-prefix/${BP2D_INSTALL_PYTHONDIR})
target_compile_definitions(bp2d_cli PRIVATE BP2D_PYTHON_FROM_BIN="${bp2d_python_from_bin}")
if(TARGET bp2d_render)
  target_link_libraries(bp2d_cli PUBLIC bp2d_render)
  target_compile_definitions(bp2d_cli PUBLIC BP2D_HAVE_RENDER=1)
endif()

add_executable(bp2d bp2d.cpp)
target_link_libraries(bp2d PRIVATE bp2d_cli)
set_target_properties(bp2d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
file(GENERATE OUTPUT $<TARGET_FILE_DIR:bp2d>/bp2d-python-path CONTENT "${PROJECT_SOURCE_DIR}/tools/python\n")
