# SPDX-License-Identifier: MIT
# Fuzz targets, one file each: fuzz_<target>.cpp defines LLVMFuzzerTestOneInput.
#  - always: <target>_replay feeds corpus/<target>/ (seeds and every crash tools/fuzz.sh found)
#    to the target once, as a ctest;
#  - with clang and -DBP2D_FUZZ=ON: <target>_fuzz, the libFuzzer binary tools/fuzz.sh runs.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
option(BP2D_FUZZ "Build libFuzzer binaries (needs clang)" OFF)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  string(REPLACE "fuzz_" "" target ${name})
  set(libs bp2d_cli)
  add_executable(${target}_replay ${src} replay_main.cpp)
  target_link_libraries(${target}_replay PRIVATE ${libs})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    add_test(NAME fuzz_replay.${target} COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_replay.${target} PROPERTIES TIMEOUT 300)
  endif()
  if(BP2D_FUZZ)
    add_executable(${target}_fuzz ${src})
    target_link_libraries(${target}_fuzz PRIVATE ${libs})
    target_compile_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
