# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(bp2d VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BP2D_TESTS "Build the GoogleTest suites" ON)
option(BP2D_RENDER "Build the OSMesa renderer (images and video)" ON)
option(BP2D_PYTHON "Build bp2d._core, the engine in process for Python (pybind11-dev)" ON)

# Reproducibility: no fused multiply-add contraction, so the same binary gives the same bytes
# whatever the optimiser decides.
add_compile_options(-Wall -Wextra -ffp-contract=off)

find_package(box2d 2.4 REQUIRED CONFIG)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CGAL 5.5 REQUIRED)  # the regular triangulation of random packings (engine/setup/packing.cpp)

add_subdirectory(engine)
if(BP2D_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(app)
add_subdirectory(tools)
if(BP2D_PYTHON)
  add_subdirectory(python)
endif()

if(BP2D_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
