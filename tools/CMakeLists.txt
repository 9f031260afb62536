# SPDX-License-Identifier: MIT

# measurement behind the coupling design (docs/model.md "Box2D coupling")
add_executable(box2d_precision box2d_precision.cpp)
target_link_libraries(box2d_precision PRIVATE box2d::box2d)
set_target_properties(box2d_precision PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# linear static reference of the lattice between its platens (tools/studies/study, docs/numerics.md)
add_executable(elastic_reference elastic_reference.cpp)
target_link_libraries(elastic_reference PRIVATE bp2d_engine)
set_target_properties(elastic_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# throughput by regime, size and stage, memory, and the LAMMPS peer side by side (docs/performance.md)
add_executable(bench bench.cpp)
target_link_libraries(bench PRIVATE bp2d_engine)
target_compile_definitions(bench PRIVATE BP2D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)

# how far libm's atan2 strays from the nearest double on a chord, against libquadmath (GCC's
# own, with the compiler): the margin behind chord_rotation_series (docs/performance.md)
add_executable(atan2_rounding atan2_rounding.cpp)
target_link_libraries(atan2_rounding PRIVATE bp2d_engine quadmath)
set_target_properties(atan2_rounding PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
