#!/usr/bin/env bash
# usage: fem_progress.sh GREENBODY_FEM SCRATCH_DIR SOURCE_DIR
# The progress line of every accepted step (load, unload, reload, tension)
# ends with "ETA N s" (fem/load_program.cpp program_fraction_done): one per
# curve.csv row, none negative, 0 s at the end of the program.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup fem scratch src -- "$@"

# check_eta NAME : the progress lines of NAME.log against NAME/curve.csv
check_eta() {
  local name=$1
  grep -E '^  (load|unload|reload|tension) +h/R = ' "$name.log" > "$name.progress"
  local n_lines n_rows n_eta last
  n_lines=$(wc -l < "$name.progress")
  n_rows=$(($(wc -l < "$name/curve.csv") - 1))
  n_eta=$(grep -cE '  ETA [0-9]+ s$' "$name.progress")
  last=$(tail -1 "$name.progress")
  expect 0 "$name: one progress line per curve row ($n_lines = $n_rows)" "" -- test "$n_lines" -eq "$n_rows"
  expect 0 "$name: every progress line ends with a non-negative ETA ($n_eta of $n_lines)" "" -- test "$n_eta" -eq "$n_lines"
  expect 0 "$name: ETA 0 s at the end of the program" "" -- bash -c "[[ '$last' == *'ETA 0 s' ]]"
}

# plate test: load, unload, reload (coarse, h/R 0.04)
"$fem" "$src/examples/granule/plate_friction.toml" --set geometry.refinement=coarse --set loading.h_max_over_R=0.04 \
  --set loading.load_steps=4 --set loading.reload=true --out plate > plate.log 2>&1
expect 0 "plate run (load, unload, reload) succeeded" "" -- test -s plate/summary.json
expect 0 "plate run: load, unload and reload lines" "" -- bash -c "grep -q '^  unload ' plate.log && grep -q '^  reload ' plate.log"
check_eta plate
# bonded pair: load, unload, tension (coarse, h/R 0.05)
"$fem" "$src/examples/granule/bonded_pair.toml" --set geometry.refinement=coarse --set loading.h_max_over_R=0.05 \
  --set loading.load_steps=4 --set bond.tension_steps=10 --out bonded > bonded.log 2>&1
expect 0 "bonded run (load, unload, tension) succeeded" "" -- test -s bonded/summary.json
expect 0 "bonded run: tension lines" "" -- grep -q '^  tension ' bonded.log
check_eta bonded
finish
