# SPDX-License-Identifier: MIT
add_library(bp2d_engine STATIC
  case.cpp
  mesostructure.cpp
  packing.cpp
  strength_law.cpp
  specimen.cpp
  failure.cpp
  contact_b2.cpp
  loading.cpp
  lab_tests.cpp
  energy.cpp
  events.cpp
  integrator.cpp
  stability.cpp
  simulation.cpp
  outputs.cpp
  static_solver.cpp
  run.cpp
  dynamic_run.cpp
  checkpoint.cpp
  vtk_output.cpp
  model.cpp
  beams.cpp
  thread_team.cpp
  lanes.cpp
  fractal.cpp
  health.cpp
  static_run.cpp
  run_folder.cpp
  manifest.cpp
  hashed_file.cpp
  run_control.cpp
)
target_include_directories(bp2d_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(bp2d_engine PUBLIC BP2D_VERSION="${PROJECT_VERSION}")
target_link_libraries(bp2d_engine
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE box2d::box2d CGAL::CGAL)

# solver.threads: std::thread (engine/thread_team.h)
find_package(Threads REQUIRED)
target_link_libraries(bp2d_engine PRIVATE Threads::Threads)

# the commit a run was built from, for summary.json's provenance (re-read when HEAD moves)
find_package(Git QUIET)
set(BP2D_GIT_HASH "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE BP2D_GIT_HASH
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_rc)
  if(NOT git_rc EQUAL 0)
    set(BP2D_GIT_HASH "unknown")
  endif()
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE git_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(git_dir AND EXISTS ${git_dir}/logs/HEAD)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${git_dir}/logs/HEAD)
  endif()
endif()
set_source_files_properties(run_control.cpp PROPERTIES COMPILE_DEFINITIONS "BP2D_GIT_HASH=\"${BP2D_GIT_HASH}\"")

# the compressed ParaView files (vtk_output.cpp); zlib1g-dev comes with libpng-dev
find_package(ZLIB REQUIRED)
target_link_libraries(bp2d_engine PRIVATE ZLIB::ZLIB)

# The vector-lane loops of the beam and integration stages (engine/lanes.h): without errno's
# branch after sqrt and without -frounding-math (CGAL's, for its own files), so that they
# vectorise. The engine never leaves round-to-nearest and does not read errno: the same bits.
set_source_files_properties(beams.cpp integrator.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-rounding-math")
