#!/bin/bash
# Peer benchmark of the two-granule FE contact: greenbody-fem beside CalculiX
# (ccx, Debian calculix-ccx) on the same half granule (quarter disk, R = 50 um,
# pole on the frictionless rigid plane, equator moved by -h/2), in one
# invocation. The ccx deck comes from make_ccx.py (Gmsh mesh of
# meshes/quarter_disk.geo, CAX8, node-to-surface penalty contact).
#
#   bench/fem_pair/run.sh [all|elastic|j2|convergence]     (default all)
#
# elastic      E = 1 GPa, nu = 0.3: F(h) at h/R = 0.001..0.005 (+ 0.01..0.04
#              for greenbody, Hencky law): both codes, Hertz, ratios.
# j2           elastic-perfectly plastic pair, E/sigma_y = 200, loading to
#              h/R = 0.1: F(h) of both codes and the ratio, both wall times.
# convergence  greenbody J2 pair at h/R = 0.3, refinement coarse/medium/fine:
#              F, differences and the observed order (loading only).
#
# Environment: GREENBODY_FEM (binary; default build-hertz/, build-fem/ or
#   build/), SCRATCH (writable folder; default a new /tmp/fem_pair.*),
#   CCX (default ccx). Reads nothing outside the repository.
set -euo pipefail
WHAT=${1:-all}
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
if [ -z "${GREENBODY_FEM:-}" ]; then
  for b in "$ROOT/build-hertz/bin/greenbody-fem" "$ROOT/build-fem/bin/greenbody-fem" "$ROOT/build/bin/greenbody-fem"; do
    [ -x "$b" ] && GREENBODY_FEM=$b && break
  done
fi
[ -x "${GREENBODY_FEM:-}" ] || { echo "run.sh: build greenbody-fem first (or set GREENBODY_FEM)" >&2; exit 2; }
CCX=${CCX:-ccx}
command -v "$CCX" > /dev/null || { echo "run.sh: ccx not found (apt-get install -y calculix-ccx)" >&2; exit 2; }
command -v gmsh > /dev/null || { echo "run.sh: gmsh not found (apt-get install -y gmsh)" >&2; exit 2; }
PYTHON=${PYTHON:-$(command -v python3)}
SCRATCH=${SCRATCH:-$(mktemp -d /tmp/fem_pair.XXXXXX)}
mkdir -p "$SCRATCH"
E=1e9 NU=0.3 R=50e-6 SY=5e6
echo "fem_pair: scratch $SCRATCH, greenbody $GREENBODY_FEM, $($CCX -v 2>&1 | grep -i version | head -1)"

now() { date +%s.%N; }
# greenbody-fem on the pair; $1 = output dir, rest = --set overrides
gb() {
  local out=$1; shift
  local sets=(--set geometry.radius_m=$R --set material.youngs_modulus_Pa=$E --set material.poisson_ratio=$NU
              --set loading.unload=false --set output.verbose=false)
  for s in "$@"; do sets+=(--set "$s"); done
  "$GREENBODY_FEM" --out "$out" "${sets[@]}" > "$out.log" 2>&1 ||
    { echo "run.sh: greenbody-fem failed, see $out.log" >&2; tail -5 "$out.log" >&2; return 1; }
}
# ccx on the pair; $1 = dir, rest = make_ccx.py deck options
ccx_run() {
  local dir=$1; shift
  "$PYTHON" "$HERE/make_ccx.py" deck --out "$dir" --nu $NU "$@" > /dev/null
  (cd "$dir" && timeout "${CCX_TIMEOUT:-3600}" "$CCX" pair > ccx.log 2>&1) ||
    { echo "run.sh: ccx failed or timed out, see $dir/ccx.log" >&2; return 1; }
  "$PYTHON" "$HERE/make_ccx.py" curve "$dir" > "$dir/curve.csv"
}

if [ "$WHAT" = all ] || [ "$WHAT" = elastic ]; then
  echo; echo "== elastic pair (E = 1 GPa, nu = 0.3, R = 50 um), greenbody Hencky, ccx linear elastic (NLGEOM)"
  # greenbody: coarse + 5 pole levels (contact faces 0.0031 R, 7 across a at h/R = 0.001)
  t0=$(now)
  gb "$SCRATCH/gb_elastic" material.model=elastic geometry.refinement=coarse geometry.pole_refinements=5 \
     loading.h_max_over_R=0.04 loading.load_steps=40
  t1=$(now)
  ccx_run "$SCRATCH/ccx_elastic" --model elastic --h-over-R 0.001,0.002,0.003,0.004,0.005 --h-pole-over-R 0.003
  t2=$(now)
  # larger contacts: pole elements 0.005 R over 0.2 R
  ccx_run "$SCRATCH/ccx_elastic_large" --model elastic --h-over-R 0.01,0.02,0.03,0.04 --h-pole-over-R 0.005 \
     --zone-over-R 0.2 --max-dh-over-R 0.005
  t3=$(now)
  "$PYTHON" "$HERE/compare.py" "$SCRATCH/gb_elastic/curve.csv" "$SCRATCH/ccx_elastic/curve.csv" --E $E --nu $NU --R $R --hertz
  "$PYTHON" "$HERE/compare.py" "$SCRATCH/gb_elastic/curve.csv" "$SCRATCH/ccx_elastic_large/curve.csv" --E $E --nu $NU \
     --R $R --hertz
  echo "  (greenbody to h/R = 0.04 in 40 steps: $(echo "$t1 - $t0" | bc) s; ccx 5 small points: $(echo "$t2 - $t1" | bc) s," \
       "4 large points: $(echo "$t3 - $t2" | bc) s)"
  echo "  greenbody deviation from Hertz to h/R = 0.04 (Hencky law):"
  "$PYTHON" - "$SCRATCH/gb_elastic/curve.csv" $E $NU $R <<'EOF'
import csv, math, sys
path, E, nu, R = sys.argv[1], *map(float, sys.argv[2:])
Es, Rs = E / (2 * (1 - nu * nu)), R / 2
print("  h/R      a/R      F/F_Hertz-1  a/sqrt(R* h)-1")
for row in csv.DictReader(open(path)):
    h, F, a = float(row["h_m"]), float(row["F_N"]), float(row["a_m"])
    k = round(h / R * 1000)
    if k in (1, 2, 3, 4, 5, 10, 20, 30, 40):
        print("  %.3f    %.4f   %+.4f       %+.4f" % (h / R, a / R, F / (4 / 3 * Es * math.sqrt(Rs) * h ** 1.5) - 1,
                                                a / math.sqrt(Rs * h) - 1))
EOF
fi

if [ "$WHAT" = all ] || [ "$WHAT" = j2 ]; then
  echo; echo "== J2 elastic-perfectly plastic pair, E/sigma_y = 200, loading to h/R = 0.1"
  t0=$(now)
  gb "$SCRATCH/gb_j2" material.model=j2 material.yield_stress_Pa=$SY material.hardening=linear \
     material.hardening_modulus_Pa=0 geometry.refinement=coarse geometry.pole_refinements=3 \
     loading.h_max_over_R=0.1 loading.load_steps=20
  t1=$(now)
  # ccx 2.20 does not converge on this J2 contact (cuts back below h/R = 0.001,
  # README); bounded by CCX_J2_TIMEOUT so that the rest of the run goes on
  if CCX_TIMEOUT=${CCX_J2_TIMEOUT:-900} ccx_run "$SCRATCH/ccx_j2" --model j2 --sigma-y-over-E 0.005 \
       --h-over-R 0.005,0.01,0.02,0.05,0.1 --h-pole-over-R 0.003 --max-dh-over-R 0.001; then
    t2=$(now)
    "$PYTHON" "$HERE/compare.py" "$SCRATCH/gb_j2/curve.csv" "$SCRATCH/ccx_j2/curve.csv" --E $E --nu $NU --R $R \
       --gb-wall "$(echo "$t1 - $t0" | bc)" --ccx-wall "$(echo "$t2 - $t1" | bc)"
  else
    echo "  ccx did not finish the J2 pair; greenbody alone ($(echo "$t1 - $t0" | bc) s):"
  fi
  "$PYTHON" - "$SCRATCH/gb_j2/curve.csv" $R $SY <<'EOF'
import csv, math, sys
path, R, sy = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
print("  h/R      F_N            a/R      F/(pi a^2 sigma_y)")
for row in csv.DictReader(open(path)):
    h, F, a = float(row["h_m"]), float(row["F_N"]), float(row["a_m"])
    if a > 0:
        print("  %.4f   %.6e   %.4f   %.3f" % (h / R, F, a / R, F / (math.pi * a * a * sy)))
EOF
fi

if [ "$WHAT" = all ] || [ "$WHAT" = convergence ]; then
  echo; echo "== mesh convergence, greenbody J2 pair (E/sigma_y = 200) at h/R = 0.3 (loading only)"
  for lev in coarse medium fine; do
    t0=$(now)
    gb "$SCRATCH/conv_$lev" material.model=j2 material.yield_stress_Pa=$SY material.hardening=linear \
       material.hardening_modulus_Pa=0 geometry.refinement=$lev loading.h_max_over_R=0.3 loading.load_steps=30
    echo "$lev $(tail -1 "$SCRATCH/conv_$lev/curve.csv" | cut -d, -f2) $(echo "$(now) - $t0" | bc)" >> "$SCRATCH/conv.txt"
  done
  "$PYTHON" - "$SCRATCH/conv.txt" <<'EOF'
import math, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
F = [float(r[1]) for r in rows]
print("  level    F_N            change vs previous   wall_s")
for i, r in enumerate(rows):
    d = "" if i == 0 else "%+.4f" % (F[i] / F[i - 1] - 1)
    print("  %-8s %.6e   %-18s   %s" % (r[0], F[i], d, r[2]))
# the levels halve the element size in the contact zone (coarse -> medium:
# one more contact-zone level; medium -> fine: one more global level)
if len(F) == 3 and (F[1] - F[0]) * (F[2] - F[1]) > 0 and F[2] != F[1]:
    p = math.log(abs((F[1] - F[0]) / (F[2] - F[1]))) / math.log(2)
    print("  observed order p = log2(|F_m - F_c| / |F_f - F_m|) = %.2f; Richardson F_inf = %.6e" %
          (p, F[2] + (F[2] - F[1]) / (2 ** p - 1)))
else:
    print("  differences not monotonic: no observed order")
EOF
fi
