#!/bin/sh
# SPDX-License-Identifier: MIT
# cmake --install into a fresh prefix, then the installed tree alone: bin/bp2d runs a short
# tension test from share/bp2d/cases, the Python package imports with the project's version from
# <prefix>/PYTHONDIR, and bp2d sweep draws its plots with the installed package (found from bin/,
# no source path compiled in).
#   install_test.sh CMAKE BINARY_DIR WORK_DIR PYTHON PYTHONDIR VERSION [SOURCE_DIR]
# With SOURCE_DIR (a Release build, no debug information), bin/bp2d must not contain that path.
set -eu
cmake=$1 build=$2 work=$3 python=$4 pydir=$5 version=$6 source=${7:-}
prefix=$work/prefix
rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log"
fail() { echo "install_test: $*" >&2; exit 1; }

[ -x "$prefix/bin/bp2d" ] || fail "no bin/bp2d"
for f in cases/cube.json cases/tension.json cases/sweeps/platens.json; do
  [ -f "$prefix/share/bp2d/$f" ] || fail "no share/bp2d/$f"
done
[ -f "$prefix/$pydir/bp2d/__init__.py" ] || fail "no $pydir/bp2d"
if [ -n "$source" ] && grep -qF "$source" "$prefix/bin/bp2d"; then fail "bin/bp2d has the source path $source compiled in"; fi
"$prefix/bin/bp2d" --version | grep -qx "bp2d $version" || fail "bp2d --version is not bp2d $version"

# a short tension test, from the installed case
"$prefix/bin/bp2d" "$prefix/share/bp2d/cases/tension.json" --out "$work/tension" --quiet \
  --set loading.max_displacement=4e-5 --set output.frames=0 || fail "the installed tension case failed (exit $?)"
for f in curve.csv cracks.csv summary.json model.bin case.json; do
  [ -s "$work/tension/$f" ] || fail "the run wrote no $f"
done
grep -q "\"bp2d_version\": *\"$version\"" "$work/tension/summary.json" || fail "summary.json has not bp2d_version $version"

# the Python package, from the prefix only (not the source tree)
got=$(cd "$work" && env -u PYTHONPATH PYTHONPATH="$prefix/$pydir" "$python" -c \
      'import bp2d, os; print(bp2d.__version__, os.path.realpath(bp2d.__file__))')
[ "${got%% *}" = "$version" ] || fail "bp2d.__version__ is ${got%% *}, not $version"
case "${got#* }" in "$(realpath "$prefix")"/*) ;; *) fail "import bp2d found ${got#* }, not the installed package" ;; esac
r=$(cd "$work" && env -u BP2D_EXE PATH=/usr/bin:/bin PYTHONPATH="$prefix/$pydir" "$python" -c \
    'import bp2d, os; r = bp2d.read_run("tension"); print(len(r.curve["load_N"]) > 0, os.path.realpath(bp2d.bp2d_executable()))')
[ "$r" = "True $(realpath "$prefix/bin/bp2d")" ] || fail "the installed package: $r (a curve read, and bin/bp2d as its binary)"

# bp2d.Simulation with the installed extension beside the package (when the build has it)
if ls "$build"/python/bp2d/_core*.so >/dev/null 2>&1; then
  s=$(cd "$work" && env -u PYTHONPATH -u BP2D_CORE_DIR PYTHONPATH="$prefix/$pydir" "$python" -c \
      'import bp2d, os; s = bp2d.Simulation("tension/case.json"); s.step(20); print(s.step_count, os.path.realpath(bp2d.engine._core.__file__))')
  case "$s" in "20 $(realpath "$prefix")"/*) ;; *) fail "the installed bp2d.Simulation: $s (20 steps, the installed bp2d._core)" ;; esac
fi

# bp2d sweep's plots with the installed package, found from bin/ (PYTHONPATH unset)
cat >"$work/sweep.json" <<JSON
{"name": "tiny", "base": "$prefix/share/bp2d/cases/tension.json",
 "set": {"loading.max_displacement": 4e-5, "output.frames": 0, "output.snapshots": 2},
 "vary": {"loading.velocity": [0.04, 0.05]},
 "plots": [{"x": "loading.velocity", "y": "peak_stress_Pa"}]}
JSON
env -u PYTHONPATH MPLBACKEND=Agg "$prefix/bin/bp2d" sweep "$work/sweep.json" --out "$work/sweep" -j 2 --quiet \
  || fail "the installed bp2d sweep failed (exit $?)"
ls "$work/sweep/plots/"*.png >/dev/null 2>&1 || fail "bp2d sweep drew no plots: $(cat "$work/sweep/logs/plots.log" 2>/dev/null)"
echo "install_test: $prefix: bin/bp2d $version, share/bp2d/cases, $pydir/bp2d, a run, a sweep and its plots"
