#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# What leaving out unneeded work saves, each as a ratio against the same run with the saving
# turned off, side by side in one run. Prints markdown (docs/leave_out.md quotes it).
#   tools/studies/leave_out.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d)
big="--set specimen.width=1.25 --set specimen.height=1.7335 --set solver.max_steps=2000 --set output.snapshots=0 --set output.curve_every=100"
field() { python3 -c "import json,sys; s=json.load(open('$1/summary.json')); print(eval(sys.argv[1]))" "$2"; }
run() { /usr/bin/time -f %e -o "$out/t" ./build/bp2d "$@" --quiet --overwrite; cat "$out/t"; }

echo "| saving | scene | with it | without it | ratio |"
echo "|---|---|---|---|---|"
for scene in prism_voids 100k; do
  if [ $scene = 100k ]; then args="cases/cube.json $big"; else args="cases/prism_voids.json"; fi
  # enclosed particles are not Box2D bodies (lazy) vs every particle a body (eager)
  run $args --set output.frames=0 --out "$out/lazy" >/dev/null
  run $args --set output.frames=0 --out "$out/eager" --eager-bodies >/dev/null
  lb=$(field "$out/lazy" "s['box2d_bodies']"); eb=$(field "$out/eager" "s['box2d_bodies']")
  lc=$(field "$out/lazy" "s['stage_wall_s']['contact']"); ec=$(field "$out/eager" "s['stage_wall_s']['contact']")
  lw=$(field "$out/lazy" "s['wall_s']"); ew=$(field "$out/eager" "s['wall_s']")
  python3 -c "print('| enclosed particles left out of Box2D (%d of %d bodies live at the end) | $scene | contact stage %.2f s, run %.2f s | contact stage %.2f s, run %.2f s | %.1fx contact, %.2fx run |' % ($lb, $eb, $lc, $lw, $ec, $ew, $ec / $lc, $ew / $lw))"
done
# no images asked: no GL context, nothing drawn (prism_voids, whole command)
t0=$(run cases/prism_voids.json --set output.frames=0 --out "$out/noimg")
t1=$(run cases/prism_voids.json --set output.frames=4 --out "$out/img")
python3 -c "print('| no image asked: no GL context, no drawing | prism_voids | %.2f s (whole command) | %.2f s with 4 stages drawn | %.2fx |' % ($t0, $t1, $t1 / $t0))"
rm -rf "$out"
