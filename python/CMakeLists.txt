# SPDX-License-Identifier: MIT
# bp2d._core, the engine in process for the Python package tools/python/bp2d (Debian's
# pybind11-dev and python3-dev; tools/bootstrap.sh installs them). Left out, with a note, without.
# a sanitized module cannot load into Debian's unsanitized python3 (the ASan runtime must come
# first in the process): the sanitizer build leaves it out, and with it its tests
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "sanitizer build: bp2d's Python module (bp2d.Simulation) left out: it cannot load into an unsanitized python3")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # the Python the tools and tests use (numpy from Debian)
endif()
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: bp2d's Python module (bp2d.Simulation) left out (apt-get install pybind11-dev)")
  return()
endif()

# a shared module holds the engine: its libraries position-independent, without semantic
# interposition so that the engine inlines as it does in the executable (the same bits either way)
foreach(t bp2d_engine bp2d_cli bp2d_render)
  if(TARGET ${t})
    set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${t} PRIVATE -fno-semantic-interposition)
  endif()
endforeach()

# NO_EXTRAS: no LTO of its own (the engine is not built with it; and lto-wrapper warns)
pybind11_add_module(bp2d_core MODULE NO_EXTRAS bp2d_module.cpp)
target_link_libraries(bp2d_core PRIVATE bp2d_cli)
# beside a copy of nothing: tools/python/bp2d finds it here (bp2d/__init__.py, $BP2D_CORE_DIR)
set(BP2D_PYTHON_CORE_DIR ${PROJECT_BINARY_DIR}/python/bp2d CACHE INTERNAL "where bp2d._core is built")
set_target_properties(bp2d_core PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${BP2D_PYTHON_CORE_DIR})

# cmake --install: beside the package (BP2D_INSTALL_PYTHONDIR/bp2d, the top CMakeLists.txt), where
# `import bp2d` finds it first
install(TARGETS bp2d_core LIBRARY DESTINATION ${BP2D_INSTALL_PYTHONDIR}/bp2d)
