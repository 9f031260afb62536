#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Side-by-side throughput of bp2d and the LAMMPS BPM peer (../shared/peers), in one run, on this
# machine, one core each, alternating, median of REPS. Prints a markdown table of particle-steps/s
# and the ratio; absolute numbers drift with the machine's load, the ratio is the result.
#   tools/studies/bench_peer.sh [REPS] [SIZES...]      (default 3; cube prism 100k)
set -euo pipefail
cd "$(dirname "$0")/../.."
reps="${1:-3}"
[ $# -gt 0 ] && shift
sizes=("${@:-cube prism 100k}")
[ $# -eq 0 ] && sizes=(cube prism 100k)
peer="${BP2D_PEER:-$(cd .. && pwd)/shared/peers/run_lammps.sh}"
[ -x build/bp2d ] || { echo "build bp2d first (tools/bootstrap.sh run)" >&2; exit 2; }
out=$(mktemp -d)
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

echo "| size | bp2d particles | LAMMPS particles | steps | bp2d particle-steps/s | LAMMPS particle-steps/s | ratio |"
echo "|---|---|---|---|---|---|---|"
for size in "${sizes[@]}"; do
  case "$size" in
    cube)  w=0.06;  h=0.0653; steps=20000 ;;   # 12 x 14 rows like the peer's 12x14
    prism) w=0.06;  h=0.1479; steps=20000 ;;   # 12 x 34
    100k)  w=1.25;  h=1.7335; steps=2000 ;;    # 250 x 400
    *) echo "unknown size $size" >&2; exit 2 ;;
  esac
  : > "$out/b" ; : > "$out/l"
  for r in $(seq "$reps"); do
    ./build/bp2d cases/cube.json --quiet --overwrite --out "$out/run" --set specimen.width=$w --set specimen.height=$h \
      --set solver.max_steps=$steps --set loading.max_displacement=0.05 --set output.snapshots=0 --set output.frames=0 \
      --set output.curve_every=100
    python3 - "$out/run/summary.json" >> "$out/b" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); t = sum(s["stage_wall_s"].values())
print(s["particles"] * s["steps"] / t, s["particles"])
PY
    line=$(bash "$peer" "$size" "$steps" | tail -n 1)
    echo "$line" | sed -E 's/.*particle_steps_per_s=([0-9.e+]+).*/\1/' >> "$out/l"
    echo "$line" | sed -E 's/^particles=([0-9]+).*/\1/' > "$out/ln"
  done
  b=$(cut -d' ' -f1 "$out/b" | median); bn=$(cut -d' ' -f2 "$out/b" | head -1)
  l=$(median < "$out/l"); ln=$(cat "$out/ln")
  python3 -c "print('| $size | $bn | $ln | $steps | %.3g | %.3g | %.2f |' % ($b, $l, $b / $l))"
done
rm -rf "$out"
