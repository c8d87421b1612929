#!/usr/bin/env bash
# usage: fem_cases.sh GREENBODY_FEM SCRATCH_DIR SOURCE_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup fem scratch src -- "$@"

# every shipped case: the solver cases of fem/cases and the granule examples
# of examples/granule (issue 4: one per feature) load and validate
shopt -s nullglob
shipped=("$src"/fem/cases/*.toml "$src"/examples/granule/*.toml)
expect 0 "at least 7 shipped fem cases (3 solver cases, 4 granule examples)" "" -- test "${#shipped[@]}" -ge 7
for f in "${shipped[@]}"; do
  c=$(basename "$(dirname "$f")")/$(basename "$f" .toml)
  expect 0 "$c.toml loads" "" -- "$fem" "$f" --dry-run --out "dry_${c//\//_}"
  expect 0 "$c.toml: effective case written" "" -- test -s "dry_${c//\//_}/effective_case.toml"
done

# the plate case end to end on a coarse mesh, small approach: load, unload to
# zero force; the documented outputs exist with their columns and keys
expect 0 "plate_friction runs (coarse, h/R = 0.02), prints the Newton table" "|r|/F_scale|unload" -- \
  "$fem" "$src/examples/granule/plate_friction.toml" --set geometry.refinement=coarse --set loading.h_max_over_R=0.02 \
  --set loading.load_steps=4 --out run
expect 0 "curve.csv header" "h_m,F_N,a_m,phase,plastic_dissipation_J" -- head -1 run/curve.csv
expect 0 "curve.csv has load and unload rows" "load|unload" -- cat run/curve.csv
expect 0 "summary.json keys" "h_max_m|F_max_N|a_max_m|residual_approach_m|max_penetration_over_a|steps|newton_iterations|wall_time_s" -- \
  cat run/summary.json
expect 0 "VTU + PVD written" "" -- test -s run/solution.pvd

# the fracture example (coarse, h/R = 0.02): the fracture quantities
expect 0 "plate_fracture runs (coarse, h/R = 0.02)" "" -- \
  "$fem" "$src/examples/granule/plate_fracture.toml" --set geometry.refinement=coarse --set loading.h_max_over_R=0.02 \
  --set loading.load_steps=3 --out fracture
expect 0 "fracture summary.json has the granule stress at F_max" "granule_stress_at_F_max|sigma1_max_Pa|love_weber_zz_Pa" -- \
  cat fracture/summary.json
expect 0 "granule_stress.csv written" "sigma1_max_Pa" -- head -1 fracture/granule_stress.csv

# the bonded pair end to end (coarse, h/R = 0.05): unloads into tension and
# separates; curve.csv has tension rows and the bonded radius, summary.json
# the pull-off quantities
expect 0 "bonded_pair runs (coarse, h/R = 0.05) and separates" "separated at h/R" -- \
  "$fem" "$src/examples/granule/bonded_pair.toml" --set geometry.refinement=coarse --set loading.h_max_over_R=0.05 \
  --set loading.load_steps=4 --set bond.tension_steps=10 --out bonded
expect 0 "bonded curve.csv has the bonded radius column" "bonded_radius_m" -- head -1 bonded/curve.csv
expect 0 "bonded curve.csv has tension rows" ",tension," -- cat bonded/curve.csv
expect 0 "bonded summary.json keys" "pull_off_force_N|work_of_separation_J|bonded_radius_m" -- cat bonded/summary.json
expect 2 "a bond without separation energy is an input error naming the key" "bond.separation_energy_J_m2" -- \
  "$fem" "$src/examples/granule/bonded_pair.toml" --set bond.separation_energy_J_m2=0 --dry-run --out bad_bond
finish
