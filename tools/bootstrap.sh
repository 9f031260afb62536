#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Fresh machine to result in one command (Debian 12):
#   tools/bootstrap.sh run [bp2d args...]   install what is missing, build (Release), run cases/prism_voids.json
#   tools/bootstrap.sh test                 the same set-up, then every test (ctest over gtest)
#   tools/bootstrap.sh build                the set-up only (the tools call it)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake ninja-build g++ pkg-config
          libbox2d-dev libeigen3-dev nlohmann-json3-dev libpng-dev libgtest-dev
          python3-numpy python3-matplotlib)  # the last two for tools/validate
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

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build

what="${1:-run}"
[ $# -gt 0 ] && shift
case "$what" in
  build) ;;
  run)  exec ./build/bp2d cases/prism_voids.json --overwrite "$@" ;;
  test) cd build && exec ctest --output-on-failure -j2 "$@" ;;
  *)    echo "usage: tools/bootstrap.sh run|test|build" >&2; exit 2 ;;
esac
