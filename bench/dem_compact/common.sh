# Shared by run.sh and ratios.sh (sourced): locate the tools, make the shared
# packing, and run greenbody-dem bench-compact on the benchmark's numbers.
#
# Environment: PEER_BENCH (default ../shared/bench/dem beside the repo),
#   GREENBODY_DEM (the greenbody-dem binary; default build-dem/ or build/),
#   SCRATCH (writable folder; default a new /tmp/dem_compact.*).
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
PEER=${PEER_BENCH:-$ROOT/../shared/bench/dem}
if [ -z "${GREENBODY_DEM:-}" ]; then
  for b in "$ROOT/build-dem/bin/greenbody-dem" "$ROOT/build/bin/greenbody-dem"; do
    [ -x "$b" ] && GREENBODY_DEM=$b && break
  done
fi
[ -x "${GREENBODY_DEM:-}" ] || { echo "$(basename "$0"): build greenbody-dem first (or set GREENBODY_DEM)" >&2; exit 2; }
PYTHON=${PYTHON:-$(command -v /usr/bin/python3 || command -v python3)}
SCRATCH=${SCRATCH:-$(mktemp -d /tmp/dem_compact.XXXXXX)}
WORK=$SCRATCH/work
RESULTS=$SCRATCH/results
mkdir -p "$WORK" "$RESULTS"

# packing N STEPS: the shared initial state and its parameters (run_bench.sh
# uses the same prefix and finds it made); sets PFX and ENV.
# With TILE=1, an N = 5000 k^2 (k >= 2) is made of k x k copies of the N = 5000
# packing side by side (gen_packing.py's pure-Python RSA takes hours at
# 500 000 on this machine): the same box L = 2 mm sqrt(N/5000), height and
# phi0, no overlaps (the 5000 packing is non-overlapping under the periodic
# minimum image), only not a new random draw.
packing() {
  PFX=$WORK/pack_${1}_0.33_12345
  local k
  k=$("$PYTHON" -c "import math; k = math.isqrt($1 // 5000); print(k if k >= 2 and 5000 * k * k == $1 else 0)")
  if [ "${TILE:-0}" = 1 ] && [ "$k" -ge 2 ] && [ ! -f "$PFX.xyz" ]; then
    packing 5000 "$2"
    PFX=$WORK/pack_${1}_0.33_12345
    "$PYTHON" - "$WORK/pack_5000_0.33_12345.xyz" "$PFX.xyz" "$k" <<'PY'
import sys
src, dst, k = sys.argv[1], sys.argv[2], int(sys.argv[3])
rows = [l.split() for l in open(src) if l.strip() and not l.startswith("#")]
L = 2.0e-3  # gen_packing.py's L5K
with open(dst + ".tmp", "w") as f:
    f.write("# %d x %d tiles of %s\n" % (k, k, src))
    for ty in range(k):
        for tx in range(k):
            for x, y, z, r in rows:
                f.write("%.17g %.17g %s %s\n" % (float(x) + tx * L, float(y) + ty * L, z, r))
import os; os.replace(dst + ".tmp", dst)
PY
  fi
  [ -f "$PFX.xyz" ] || "$PYTHON" "$PEER/gen_packing.py" "$1" "$2" "$PFX" 0.33 0.62 12345
  "$PYTHON" "$PEER/gen_packing.py" "$1" "$2" "$PFX" 0.33 0.62 12345 --env-only 2> /dev/null
  ENV=${PFX}_${2}.env
}
val() { grep "^$1=" "$ENV" | cut -d= -f2; }

# greenbody OUT THREADS STEPS [--set ...]: bench-compact on the packing of the
# last `packing` call, every benchmark parameter from its .env; the process's
# wall/user/sys seconds and peak RSS go to OUT.time.
greenbody() {
  local out=$1 threads=$2 steps=$3
  shift 3
  # The environment's OMP_WAIT_POLICY / GOMP_SPINCOUNT as they are (none by
  # default): the team waits inside the steps at the engine's own barriers
  # (dem/engine/team_barrier.h: a bounded spin, then a futex sleep), so the
  # default no longer spins for milliseconds on a shared machine; libgomp's
  # policy only governs the fork and join once per list rebuild and the
  # build's own loops. (Before session 7 this set passive: libgomp's default
  # spinning at the per-step barriers made 2 threads 19x slower than one
  # under a load of 14.)
  # The 1-minute load average before and after (other users' work: a wall
  # ratio measured under load is the scheduler's, not the code's).
  cut -d' ' -f1 /proc/loadavg > "$out.load"
  OMP_NUM_THREADS=$threads /usr/bin/time -f "%e %U %S %M" -o "$out.time" \
    "$GREENBODY_DEM" bench-compact "$HERE/compact.toml" \
      --set packing.file="$PFX.xyz" --set packing.density_kg_per_m3="$(val RHO)" \
      --set box.length_m="$(val LBOX)" --set box.wall_friction="$(val MU)" \
      --set punch.start_height_m="$(val H0)" --set punch.speed_m_per_s="$(val VWALL)" \
      --set run.steps="$steps" --set run.time_step_s="$(val DT)" --set run.skin_m="$(val SKIN)" \
      --set run.friction="$(val MU)" --set law.restitution="$(val EREST)" \
      --set law.youngs_modulus_Pa="$(val YM)" --set law.poisson_ratio="$(val NU)" \
      "$@" --out "$out" > "$out.log" 2>&1 || { cat "$out.log" >&2; exit 1; }
  cut -d' ' -f1 /proc/loadavg >> "$out.load"
}
