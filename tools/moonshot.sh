#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Issue 12's moonshot, end to end: a million particles in compression for 1e5 steps, as a user
# runs it (bp2d with its outputs, checkpoints and health checks; no pictures). The cube's case
# (Table 1) on a 5 m x 4.33 m block of 5 mm rods: 998,501 particles, 2,991,506 beams.
# The platen moves 0.153 m/s for 0.09 s (13.8 mm, 3.2e-3 of the height; the 60 mm cube peaks at
# 2.5e-3): 1e5 steps of 0.9 us. At the cube's 1 us (1.06x the all-contacts bound, 9.39e-7 s) the
# block's crushed packing went unstable at step 66,100 (10.1 mm, 49.5 MPa, still rising): the
# energy check stopped the run (Dec 24, fifth session). Measured at 0.9 us (docs/performance.md):
# 65,184 steps in 44.3 min on two threads, the load still rising at 44.1 MPa (8.98 mm), stopped
# by Ctrl-C, which keeps every output; bp2d --resume OUT_DIR continues it. The load rises past
# the cube's 29.9 MPa because the platen is fast, not because the block is big: a 1.6 m block at
# this speed is as strong, and at this strain rate (0.048 m/s) it peaks at 31 MPa
# (docs/changelog.md, Dec 23 second session).
#   tools/moonshot.sh [BUILD_DIR] [THREADS] [OUT_DIR]
# Prints the run's last lines and GNU time's wall clock and peak RSS; the curve is OUT_DIR/curve.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
threads="${2:-2}"
out="${3:-out/moonshot}"
/usr/bin/time -f "wall %e s, peak RSS %M kB" "$build/bp2d" cases/cube.json --out "$out" --overwrite --threads "$threads" \
  --set name=moonshot --set specimen.width=5.0 --set specimen.height=4.33 \
  --set loading.velocity=0.153 --set loading.max_displacement=0.01377 --set solver.dt=9e-7 \
  --set output.frames=0 --set output.snapshots=4 --set output.curve_every=100
