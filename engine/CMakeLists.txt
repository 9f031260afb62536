# SPDX-License-Identifier: MIT
add_library(bp2d_engine STATIC
  case.cpp
  specimen.cpp
  failure.cpp
  contact_b2.cpp
  loading.cpp
  integrator.cpp
  stability.cpp
  simulation.cpp
  outputs.cpp
  static_solver.cpp
  run.cpp
  model.cpp
  beams.cpp
  fractal.cpp
  health.cpp
  static_run.cpp
)
target_include_directories(bp2d_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(bp2d_engine PUBLIC BP2D_VERSION="${PROJECT_VERSION}")
target_link_libraries(bp2d_engine
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE box2d::box2d)
