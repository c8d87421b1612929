#!/bin/bash
# Wall and CPU time of `greenbody-calibrate all` on the bundled Powder A
# example (plate tests + fractures + pull-off), per mesh level, from an EMPTY
# FE cache, with the FE runs and the wall time of each phase (material fit,
# inverse-FE bond fit, law grid, fracture run) and an idle-machine estimate.
#
#   bench/calibrate/run.sh [LEVEL ...]          (default: coarse medium)
#   bench/calibrate/run.sh --analyse SCRATCH/LEVEL ...   (re-read finished logs)
#
# For each level, one after the other (one long run at a time), niced:
#   1. baseline: one greenbody-fem plate run as the material fit makes it
#      (the bundled test A2: D = 100 um, h_max/R = 0.3, plate friction 0.3, the
#      true material E 1 GPa, sigma_y0 5 MPa, H 50 MPa), timed;
#   2. greenbody-calibrate all examples/powder_A/calibrate.toml
#      --set fem.refinement=LEVEL, timed (/usr/bin/time: user + sys of
#      calibrate and of every FE child it waited for), its stdout line-buffered
#      (stdbuf) and stamped with the elapsed wall time of each line, so the
#      phases are timed from the log (calibrate prints no per-phase times).
# Prints one table row per level and writes SCRATCH/results.csv.
#
# Phases (from the lines calibrate prints): material = "all: step 1/2" to
# "all: step 2/2"; bond = "all: step 2/2" (the closed-form start's loading run,
# then the inverse FE) to "law: material E"; law grid + fracture = the FE
# batches after "law: material E" to the end. FE runs of a
# phase = the "to run" counts of its "fe: N runs, C cached, P to run" batches.
# Each finished run prints its own CPU seconds (calibrate/fem_runner.cpp), so
# per batch the idle 2-core wall is at least max(sum CPU / jobs, longest run);
# the idle estimate is the sum of that over the batches plus calibrate's own CPU
# (total CPU - FE CPU; serial), which is >= max(total CPU / 2, critical path).
#
# Environment: BUILD (build folder with bin/greenbody-calibrate and
#   bin/greenbody-fem; default build-calbench/, build-cal/ or build/), SCRATCH
#   (writable folder; default a new /tmp/calibrate_bench.*), JOBS (FE processes
#   at a time, the example's [fem] jobs = 2), EXTRA (more --set overrides for
#   `all`), NICE (niceness, default 10), CASE (the calibrate case; default
#   examples/powder_A/calibrate.toml of this tree).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
JOBS=${JOBS:-2}
NICE=${NICE:-10}

HEADER="level,baseline_wall_s,baseline_cpu_s,all_wall_s,all_cpu_s,plate_run_equivalents,material_fe_runs,material_wall_s,material_fe_cpu_s,bond_fe_runs,bond_wall_s,bond_fe_cpu_s,grid_and_fracture_fe_runs,grid_and_fracture_wall_s,grid_and_fracture_fe_cpu_s,calibrate_self_cpu_s,cpu_over_jobs_s,critical_path_s,idle_estimate_s,idle_estimate_longest_first_s"
if [ "${1:-}" = "--analyse" ]; then  # re-read finished runs: run.sh --analyse SCRATCH/LEVEL ...
  shift
  for d in "$@"; do python3 "$HERE/analyse.py" --runs "$d" "$JOBS"; done
  exit 0
fi

if [ -z "${BUILD:-}" ]; then
  for b in "$ROOT/build-calbench" "$ROOT/build-cal" "$ROOT/build"; do
    [ -x "$b/bin/greenbody-calibrate" ] && [ -x "$b/bin/greenbody-fem" ] && BUILD=$b && break
  done
fi
CAL=${BUILD:-}/bin/greenbody-calibrate
FEM=${BUILD:-}/bin/greenbody-fem
[ -x "$CAL" ] && [ -x "$FEM" ] || { echo "run.sh: build greenbody-calibrate and greenbody-fem first (or set BUILD)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "run.sh: needs /usr/bin/time (apt-get install time)" >&2; exit 2; }
command -v stdbuf > /dev/null || { echo "run.sh: needs stdbuf (coreutils)" >&2; exit 2; }
SCRATCH=${SCRATCH:-$(mktemp -d /tmp/calibrate_bench.XXXXXX)}
EXTRA=${EXTRA:-}
LEVELS=("$@")
[ ${#LEVELS[@]} -gt 0 ] || LEVELS=(coarse medium)
mkdir -p "$SCRATCH"
CASE=${CASE:-$ROOT/examples/powder_A/calibrate.toml}

# stamp: prefixes each line with the wall seconds since the stamp started.
stamp() {
  local t0=${EPOCHREALTIME/./} line now
  while IFS= read -r line; do
    now=${EPOCHREALTIME/./}
    printf '%d.%02d %s\n' $(((now - t0) / 1000000)) $((((now - t0) / 10000) % 100)) "$line"
  done
}

echo "calibrate bench: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?'), BUILD=$BUILD, CASE=$CASE, jobs $JOBS, nice $NICE"
echo "$HEADER" > "$SCRATCH/results.csv.tmp"
for level in "${LEVELS[@]}"; do
  dir="$SCRATCH/$level"
  rm -rf "$dir" && mkdir -p "$dir"
  # 1. one plate run (FemPlateModel::overrides of A2 at the truth)
  nice -n "$NICE" /usr/bin/time -f '%e %U %S' -o "$dir/baseline.time" "$FEM" \
    --set contact.kind=plate --set contact.friction=0.3 --set geometry.refinement="$level" \
    --set material.model=j2 --set material.hardening=linear --set geometry.radius_m=5e-5 \
    --set material.youngs_modulus_Pa=1e9 --set material.poisson_ratio=0.3 --set material.yield_stress_Pa=5e6 \
    --set material.hardening_modulus_Pa=5e7 --set loading.h_max_over_R=0.3 --set loading.unload=true \
    --out "$dir/baseline" > "$dir/baseline.log" 2>&1
  echo "$level: one FE plate run: $(tail -1 "$dir/baseline.time" | awk '{printf "%s s wall, %.2f s CPU", $1, $2 + $3}')"
  # 2. the whole calibration, empty cache (its own OUT/fe_runs)
  echo "$level: calibrate all started $(date -u +%H:%M:%S) UTC, load $(cut -d' ' -f1 /proc/loadavg); log $dir/all.log"
  set +e
  # shellcheck disable=SC2086
  GREENBODY_FEM=$FEM nice -n "$NICE" /usr/bin/time -f '%e %U %S' -o "$dir/all.time" stdbuf -oL "$CAL" all "$CASE" \
    --set fem.refinement="$level" --set fem.jobs="$JOBS" --set fem.executable="\"$HERE/timed_fem.sh\"" $EXTRA \
    --out "$dir/all" 2>&1 \
    | stamp > "$dir/all.log"
  rc=${PIPESTATUS[0]}
  set -e
  echo "$rc" > "$dir/all.rc"
  python3 "$HERE/analyse.py" "$dir" "$JOBS"
  python3 "$HERE/analyse.py" --csv "$dir" "$JOBS" >> "$SCRATCH/results.csv.tmp"
  echo "$level: exit $rc"
done
mv "$SCRATCH/results.csv.tmp" "$SCRATCH/results.csv"
column -s, -t < "$SCRATCH/results.csv"
echo "results: $SCRATCH/results.csv (logs in $SCRATCH/<level>/)"
