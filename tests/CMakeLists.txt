# SPDX-License-Identifier: MIT
include(GoogleTest)

# one executable per engine topic, each headed with the file it tests
foreach(topic beam_kernel failure static_solver dynamics stability case cli determinism fractal elastic_reference
              output_folder hostile_input contact_frame mesostructure calibrate sweep)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${topic}_test.cpp)
    continue()
  endif()
  add_executable(${topic}_test ${topic}_test.cpp)
  target_link_libraries(${topic}_test PRIVATE bp2d_cli GTest::gtest_main)
  target_compile_definitions(${topic}_test PRIVATE
    BP2D_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BP2D_BINARY_DIR="${PROJECT_BINARY_DIR}" BP2D_EXE="$<TARGET_FILE:bp2d>")
  add_dependencies(${topic}_test bp2d)
  gtest_discover_tests(${topic}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render.cmake AND TARGET bp2d_render)
  include(${CMAKE_CURRENT_SOURCE_DIR}/render.cmake)
endif()

# fuzz targets: their corpora (seeds and every crash found) replayed as regression tests
add_subdirectory(fuzz)

# tools/validate's band classifier on synthetic crack sets, with the first Python 3 that has numpy
# (/usr/bin/python3 first: tools/validate runs it, with Debian's python3-numpy)
foreach(bp2d_python /usr/bin/python3 python3)
  execute_process(COMMAND ${bp2d_python} -c "import numpy" RESULT_VARIABLE bp2d_python_rc OUTPUT_QUIET ERROR_QUIET)
  if(bp2d_python_rc EQUAL 0)
    add_test(NAME validate_self_test COMMAND ${bp2d_python} ${PROJECT_SOURCE_DIR}/tools/validate.py --self-test)
    set_tests_properties(validate_self_test PROPERTIES TIMEOUT 60)
    break()
  endif()
endforeach()
