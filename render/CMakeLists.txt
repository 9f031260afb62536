# SPDX-License-Identifier: MIT
# bp2d_render: the offline renderer (images and video of a run's output files). It reads the
# files itself; of the engine it uses the run folder (its lock and journal) and the manifest. Debian packages: libosmesa6-dev libpng-dev
# libfreetype-dev fonts-dejavu-core pkg-config (and ffmpeg at run time for video.mp4).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)

add_library(bp2d_render STATIC
  run_files.cpp
  image.cpp
  text.cpp
  png_io.cpp
  gl_context.cpp
  frame.cpp
  plot.cpp
  fractal_plot.cpp
  magnitude_plot.cpp
  sheet.cpp
  video.cpp
  render.cpp
  render_cli.cpp
)
target_include_directories(bp2d_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(bp2d_render PUBLIC cxx_std_20)
target_link_libraries(bp2d_render PRIVATE PkgConfig::OSMESA PNG::PNG Freetype::Freetype)
target_link_libraries(bp2d_render PUBLIC bp2d_engine)

# bp2d_render_bench: times a synthetic 100,000-particle frame (not built by default)
add_executable(bp2d_render_bench EXCLUDE_FROM_ALL bench.cpp)
target_link_libraries(bp2d_render_bench PRIVATE bp2d_render)
