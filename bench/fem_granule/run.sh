#!/usr/bin/env bash
# Validation of the fem granule physics (issue 4) at the converged mesh:
#   run.sh [all|pulloff|energy|regime|plate|friction|scaling|convergence|fine|tables] [OUT]
# pulloff   bonded pair, strength-controlled (sigma_b 1 MPa, G_b 1 J/m^2):
#           h_max/R 0.05 / 0.1 / 0.2 / 0.3 on `medium`, 0.1 also on `fine`
# energy    the regime sweep at fixed a_max (h_max/R 0.1, sigma_b 2 MPa, G_LIST=...
#           G_b over three decades; coarse + 2 pole levels)
# regime    the same sweep on `medium` (the converged mesh; REGIME_G="..." the
#           G_b, REGIME_FINE="..." those also on `fine`): OUT/regime.csv and
#           OUT/regime.png (the points and both asymptotes, also beside this script)
# plate     porous (Deshpande-Fleck, D0 0.48) vs J2 plate test, mu 0.3, to h/D 0.2,
#           unload, reload
# friction  J2 (linear hardening) and porous plate test, mu 0 / 0.1 to h/R 0.3
#           (mu 0.3 = step 30 of the plate runs); MU_LIST="..." overrides
# scaling   F ~ d^2: J2 plate test at R 25 um to h/D 0.05 vs plate_j2 (R 50 um)
# convergence  J2 and porous plate test on `fine` to h/D 0.05
# fine      on `fine`: mu 0 and 0.3 to h/R 0.3, porous and J2 (mesh
#           convergence of the loading branch and of the friction effect)
# tables    only the tables and PNGs from existing runs (tables.py)
# MESH=coarse|medium (default medium) for plate, friction and scaling. Runs one FE
# process at a time under nice; results in OUT (default
# out/fem_granule), tables on stdout and in OUT/tables.md, PNGs in OUT.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$here/../.." && pwd)
FEM=${GREENBODY_FEM:-$ROOT/build/bin/greenbody-fem}
what=${1:-all}
OUT=${2:-$ROOT/out/fem_granule}
mkdir -p "$OUT"
[[ -x "$FEM" ]] || { echo "run.sh: greenbody-fem not found at $FEM (set GREENBODY_FEM)" >&2; exit 2; }

# fem NAME CASE --set ... : one run into OUT/NAME (skipped when its summary exists)
fem() {
  local name=$1 case=$2
  shift 2
  local sets=()
  for s in "$@"; do sets+=(--set "$s"); done
  if [[ -s "$OUT/$name/summary.json" ]]; then echo "  $name: done before"; return 0; fi
  local t0=$SECONDS
  [[ $case == /* ]] || case=$ROOT/$case
  if nice "$FEM" "$case" --out "$OUT/$name" --set output.vtu_every=0 "${sets[@]}" > "$OUT/$name.log" 2>&1; then
    echo "  $name: $((SECONDS - t0)) s"
  else
    echo "  $name: FAILED after $((SECONDS - t0)) s, see $OUT/$name.log" >&2
  fi
}

bond=examples/granule/bonded_pair.toml
# The bonded case without its [bond] table, in OUT (fem rejects the bond keys
# when bond.strength_Pa = 0); prints its path.
unbonded_case() {
  sed '/^\[bond\]/,/^\[/{/^\[bond\]/d;/^\[/!d}' "$ROOT/$bond" > "$OUT/unbonded_pair.toml"
  echo "$OUT/unbonded_pair.toml"
}
pulloff() {
  echo "== pull-off vs h_max (strength-controlled), medium and fine"
  for H in 0.05 0.1 0.2 0.3; do fem "pulloff_medium_$H" $bond geometry.refinement=medium loading.h_max_over_R=$H; done
  fem pulloff_fine_0.1 $bond geometry.refinement=fine loading.h_max_over_R=0.1
}
energy() {
  echo "== regime sweep, h_max/R 0.1, sigma_b 2 MPa, coarse + 2 pole levels"
  local mesh=(geometry.refinement=coarse geometry.pole_refinements=2 geometry.pole_zone_over_R=0.4
              loading.h_max_over_R=0.1 loading.load_steps=10)
  # the unbonded unloading on the same mesh: F_u(a), the reference of the general JKR/Maugis balance
  fem energy_unbonded "$(unbonded_case)" "${mesh[@]}"
  for G in ${G_LIST:-0.005 0.02 0.08 0.3 1.2 5}; do
    fem "energy_G$G" $bond "${mesh[@]}" bond.strength_Pa=2e6 bond.separation_energy_J_m2=$G
  done
}
# The regime sweep on the converged mesh (medium; README "Bond regimes"):
# h_max/R 0.1 (the default 20 load steps, as pulloff_medium_0.1), sigma_b 2 MPa,
# G_b over three decades, so psi = E* G_b / (sigma_b^2 a_max) spans both
# regimes; plus the unbonded unloading on the same mesh (F_u(c) of the LEFM
# reference). REGIME_FINE="G ..." also runs those G_b on `fine`.
regime() {
  echo "== regime sweep on medium, h_max/R 0.1, sigma_b 2 MPa, G_b ${REGIME_G:-0.005 0.02 0.08 0.3 1.2 5} J/m^2"
  local m
  for m in medium ${REGIME_FINE:+fine}; do
    local mesh=(geometry.refinement=$m loading.h_max_over_R=0.1)
    # REGIME_NO_UNBONDED=1: not the unbonded run (another run.sh in parallel makes it)
    [[ -n ${REGIME_NO_UNBONDED:-} ]] || fem "regime_unbonded_$m" "$(unbonded_case)" "${mesh[@]}"
    local list=${REGIME_G:-0.005 0.02 0.08 0.3 1.2 5}
    [[ $m == fine ]] && list=$REGIME_FINE
    for G in $list; do
      fem "regime_G${G}_$m" $bond "${mesh[@]}" bond.strength_Pa=2e6 bond.separation_energy_J_m2=$G
    done
  done
}
# The J2 runs use plate_fracture.toml (J2, linear hardening: same E, nu,
# sigma_y 5 MPa, H 50 MPa, mu 0.3 as plate_porous.toml): the porous-only keys
# of plate_porous.toml do not apply to J2 and are rejected.
j2_case=examples/granule/plate_fracture.toml
df_case=examples/granule/plate_porous.toml
plate() {
  local mesh=${MESH:-medium}
  echo "== porous vs J2 plate test, mu 0.3, h/D 0.2, load - unload - reload, $mesh"
  # 40 steps to h/R 0.4: the first 30 are those of the friction runs to h/R 0.3
  # (same h targets), so the mu = 0.3 friction point is this run's step 30;
  # VTU every 10 steps (h/R 0.1, 0.2, 0.3, 0.4) for the slip at the plate.
  local prog=(geometry.refinement=$mesh loading.h_max_over_R=0.4 loading.load_steps=40
              loading.unload=true loading.reload=true output.vtu_every=10)
  fem "plate_deshpande_fleck_$mesh" $df_case "${prog[@]}"
  fem "plate_j2_$mesh" $j2_case "${prog[@]}"
}
friction() {
  local mesh=${MESH:-medium}
  echo "== friction, plate test to h/R 0.3 (load), mu 0 / 0.1 (0.3: plate runs, step 30), J2 and porous, $mesh"
  for mu in ${MU_LIST:-0 0.1}; do
    for m in j2 deshpande_fleck; do
      local c=$j2_case; [[ $m == j2 ]] || c=$df_case
      fem "friction_${m}_${mu}_$mesh" $c contact.friction=$mu geometry.refinement=$mesh \
        loading.h_max_over_R=0.3 loading.load_steps=30 loading.unload=false loading.reload=false output.vtu_every=10
    done
  done
}
scaling() {
  local mesh=${MESH:-medium}
  echo "== F ~ d^2: J2 plate test of a granule of half the diameter (R 25 um) to h/D 0.05, $mesh"
  # the first 10 steps of plate_j2_$mesh (same h/R targets)
  fem "scaling_j2_R25um_$mesh" $j2_case geometry.radius_m=25e-6 geometry.refinement=$mesh \
    loading.h_max_over_R=0.1 loading.load_steps=10 loading.unload=false
}
convergence() {
  echo "== mesh convergence: plate test on fine to h/D 0.05 (first 10 steps of the plate runs)"
  for m in j2 deshpande_fleck; do
    local c=$j2_case; [[ $m == j2 ]] || c=$df_case
    fem "convergence_${m}_fine" $c geometry.refinement=fine loading.h_max_over_R=0.1 loading.load_steps=10 \
      loading.unload=false loading.reload=false
  done
}
fine() {
  echo "== fine mesh: mu 0 and 0.3 to h/R 0.3 (the first 30 steps of plate), porous and J2"
  for m in deshpande_fleck j2; do
    local c=$j2_case; [[ $m == j2 ]] || c=$df_case
    for mu in 0 0.3; do
      fem "friction_${m}_${mu}_fine" $c contact.friction=$mu geometry.refinement=fine loading.h_max_over_R=0.3 \
        loading.load_steps=30 loading.unload=false loading.reload=false
    done
  done
}
case $what in
  all) energy; regime; plate; friction; scaling; convergence; fine; pulloff ;;
  pulloff|energy|regime|plate|friction|scaling|convergence|fine) $what ;;
  tables) ;;
  *) echo "run.sh: unknown part '$what'" >&2; exit 2 ;;
esac
/usr/bin/python3 "$here/tables.py" "$OUT"
