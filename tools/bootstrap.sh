#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Fresh machine to result in one command (Debian 12):
#   tools/bootstrap.sh run [bp2d args...]   install what is missing, build (Release), run cases/prism_voids.json
#   tools/bootstrap.sh test                 the same set-up, then every test (ctest over gtest), in the
#                                           Release build and again under AddressSanitizer + UBSan
#   tools/bootstrap.sh sanitize             the sanitizer suite alone (build-asan/)
#   tools/bootstrap.sh build                the set-up only (the tools call it)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake ninja-build g++ pkg-config
          libbox2d-dev libeigen3-dev nlohmann-json3-dev libpng-dev libgtest-dev libcgal-dev pybind11-dev python3-dev
          python3-numpy python3-matplotlib   # tools/validate, tools/studies/study, tools/python (bp2d)
          python3-jsonschema                 # tests/case_schema_test: bp2d schema against the shipped cases
          slurm-wlm munge)                   # bp2d sweep --slurm, tested on a localhost Slurm
packages+=(zlib1g-dev python3-vtk9)  # the ParaView files; VTK's reader for tests/vtk_readback.py
[ -f render/CMakeLists.txt ] && packages+=($(cat render/debian-packages.txt 2>/dev/null || true))

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "bootstrap: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

what="${1:-run}"
[ $# -gt 0 ] && shift

# The builds are CMakePresets.json's: release (build/) and asan (build-asan/). BP2D_WERROR=ON
# (the default of `test`, so CI's) makes bp2d's warnings errors.
werror="${BP2D_WERROR:-OFF}"
[ "$what" = test ] && werror="${BP2D_WERROR:-ON}"

# the suite again with AddressSanitizer and UndefinedBehaviorSanitizer (float-cast-overflow
# included), every report fatal (the asan presets); the one leak exempted is Mesa's, inside
# OSMesaCreateContextAttribs (render/gl_context.cpp)
sanitize() {
  cmake --preset asan -DBP2D_WERROR="$werror" >/dev/null
  cmake --build --preset asan
  ctest --preset asan "$@"
}

if [ "$what" != sanitize ]; then
  cmake --preset release -DBP2D_WERROR="$werror" >/dev/null
  cmake --build --preset release
fi

case "$what" in
  build) ;;
  run)  exec ./build/bp2d cases/prism_voids.json --overwrite "$@" ;;
  test) ctest --preset release "$@"; sanitize "$@" ;;
  sanitize) sanitize "$@" ;;
  *)    echo "usage: tools/bootstrap.sh run|test|sanitize|build" >&2; exit 2 ;;
esac
