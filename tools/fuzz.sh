#!/bin/sh
# SPDX-License-Identifier: MIT
# tools/fuzz.sh [SECONDS]: builds every fuzz target (tests/fuzz/fuzz_<target>.cpp) with libFuzzer,
# AddressSanitizer and UBSan in build-fuzz/, runs each <target>_fuzz for SECONDS (default 600),
# one at a time, on a scratch copy of tests/fuzz/corpus/<target>/, and copies every crash-*,
# timeout-* and oom-* input it finds into tests/fuzz/corpus/<target>/ (where <target>_replay
# replays it as a ctest). Exit 1 if anything was found. BP2D_FUZZ_JOBS=2 runs two targets at once.
set -eu

seconds=${1:-600}
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-fuzz"

# the project's own packages (the renderer's too), then clang and its runtime (libFuzzer, sanitizers)
"$root/tools/bootstrap.sh" build >/dev/null
if ! command -v clang++-14 >/dev/null 2>&1 || ! dpkg -s libclang-rt-14-dev >/dev/null 2>&1; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update
  $sudo apt-get install -y clang-14 libclang-rt-14-dev
fi

CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBP2D_FUZZ=ON \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow -fno-sanitize-recover=all" >/dev/null
targets=$(ninja -C "$build" -t targets all | sed -n 's/^\([A-Za-z0-9_]*_fuzz\): .*/\1/p' | grep -v '^cmake_' | sort -u)
if [ -z "$targets" ]; then
  echo "fuzz.sh: no fuzz targets (tests/fuzz/fuzz_*.cpp)" >&2
  exit 2
fi
# shellcheck disable=SC2086
cmake --build "$build" --target $targets

# BP2D_FUZZ_JOBS=N runs N targets at once (each on one core), their findings gathered after
jobs=${BP2D_FUZZ_JOBS:-1}
found=0
fuzz_one() {
  t=$1
  name=${t%_fuzz}
  corpus="$root/tests/fuzz/corpus/$name"
  work=$(mktemp -d "${TMPDIR:-/tmp}/bp2d_fuzz_$name.XXXXXX")
  mkdir -p "$work/corpus" "$work/artifacts"
  [ -d "$corpus" ] && cp -R "$corpus/." "$work/corpus/"
  echo "fuzz.sh: $t for $seconds s (log $work/log)"
  # libFuzzer exits non-zero on a finding; keep going to the next target
  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/tests/fuzz/$t" "$work/corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$work/artifacts/" -print_final_stats=1 >"$work/log" 2>&1 || true
  grep -E '^(stat::number_of_executed_units|#[0-9]+[[:space:]]+DONE)' "$work/log" | sed "s/^/  $name: /" || true
  for a in "$work/artifacts"/crash-* "$work/artifacts"/timeout-* "$work/artifacts"/oom-* "$work/artifacts"/leak-*; do
    [ -e "$a" ] || continue
    found=1
    mkdir -p "$corpus"
    cp "$a" "$corpus/"
    echo "fuzz.sh: $name found $(basename "$a") -> tests/fuzz/corpus/$name/$(basename "$a"):"
    od -c "$a" | head -20
    grep -E 'ERROR|SUMMARY|fuzz_[a-z]+:|runtime error' "$work/log" | head -5 || true
  done
  return $found
}
pids=""
for t in $targets; do
  fuzz_one "$t" &
  pids="$pids $!"
  while :; do
    running=0
    for p in $pids; do kill -0 "$p" 2>/dev/null && running=$((running + 1)); done
    [ "$running" -lt "$jobs" ] && break
    sleep 1
  done
done
for p in $pids; do wait "$p" || found=1; done
exit $found
