#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Checkpoint size and write time per particle, and the ParaView stage size, on square specimens
# of growing size (docs/benchmark.md "Checkpoints"): each run is stopped by SIGTERM after its
# first step, which writes one checkpoint (fsync included) and one VTK stage at step 0.
#   tools/studies/bench_checkpoint.sh [BUILD_DIR] [SIDES_M...]
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build}"
shift || true
sides=("${@:-0.1 0.3 1.0}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '| particles | beams | checkpoint bytes | bytes/particle | write s | us/particle | state_0000.vtp bytes | vtp bytes/particle |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for side in ${sides[@]}; do
  out="$work/o$side"
  err=$("$build/bp2d" cases/cube.json --out "$out" --set specimen.width=$side --set specimen.height=$side \
        --set output.vtk=true --set output.snapshots=1 --set output.frames=0 --test-signal 15@1 2>&1 || true)
  np=$(sed -n 's/.*: \([0-9]*\) particles, \([0-9]*\) beams.*/\1/p' <<<"$err" | head -1)
  nb=$(sed -n 's/.*: \([0-9]*\) particles, \([0-9]*\) beams.*/\2/p' <<<"$err" | head -1)
  secs=$(sed -n 's/.*checkpoint written ([0-9.e+-]* MB in \([0-9.]*\) s).*/\1/p' <<<"$err")
  bytes=$(stat -c %s "$out"/checkpoint.*.bin | head -1)
  vtp=$(stat -c %s "$out/vtk/state_0000.vtp")
  awk -v np="$np" -v nb="$nb" -v b="$bytes" -v s="$secs" -v v="$vtp" \
    'BEGIN { printf "| %d | %d | %d | %.1f | %.3f | %.2f | %d | %.1f |\n", np, nb, b, b / np, s, 1e6 * s / np, v, v / np }'
done
