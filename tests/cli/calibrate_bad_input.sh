#!/usr/bin/env bash
# usage: calibrate_bad_input.sh GREENBODY_CALIBRATE SCRATCH_DIR SOURCE_DIR
# Each bad plate-test file (and, for `material --fractures` and `all`, each
# bad fracture file) is refused before any FE run: exit 2, the message
# names file:line (or the test) and the problem, and --out does not exist
# afterwards. The good file the bad ones are made from is accepted by the
# reader (checked with an FE executable that cannot start, so the run fails
# later, with another message, after the inputs were read).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup calibrate scratch src -- "$@"

header='test_id,granule_diameter_m,approach_m,force_N'
# A good test: 12 loading rows, 4 unloading rows.
good_rows() {
  local id=$1
  for k in 0 1 2 3 4 5 6 7 8 9 10 11; do echo "$id,1e-4,${k}e-7,$((k * k))e-4"; done
  for k in 10 8 6 5; do echo "$id,1e-4,${k}e-7,$((k * k / 4))e-4"; done
}
{ echo "$header"; good_rows A; } > good.csv

# refused NAME "what" "expected fragments" ARGS...: `calibrate ARGS --out
# out_NAME` exits 2 naming the fragments and leaves no out_NAME.
refused() {
  local name=$1 what=$2 fragments=$3
  shift 3
  expect 2 "$what: $name is refused" "$fragments" -- "$calibrate" "$@" --out "out_$name"
  if [[ -e "out_$name" ]]; then
    failed=$((failed + 1))
    echo "FAIL $name: --out out_$name exists after the input error"
  else
    passed=$((passed + 1))
    echo "ok   $name: nothing in --out"
  fi
}
# bad_case NAME "expected fragments": NAME.csv was written just before.
bad_case() { refused "$1" material "$2" material --tests "$1.csv"; }
# from_good NAME SED-SCRIPT: the good file with one line edited.
from_good() { sed "$2" good.csv > "$1.csv"; }

printf 'test_id,granule_diameter_m,approach_m\nA,1e-4,0\n' > missing_column.csv
bad_case missing_column "missing_column.csv|force_N"
from_good text_in_number '4s/,[^,]*,\([^,]*\)$/,abc,\1/'
bad_case text_in_number "text_in_number.csv:4|approach_m"
from_good nan_force '3s/,[^,]*$/,nan/'
bad_case nan_force "nan_force.csv:3|force_N"
from_good negative_diameter '2s/,1e-4,/,-1e-4,/'
bad_case negative_diameter "negative_diameter.csv:2|granule_diameter_m"
from_good non_monotone_loading '6s/,4e-7,/,1e-7,/'
bad_case non_monotone_loading "non_monotone_loading.csv:6|approach_m|decreases before"
from_good non_monotone_unloading '16s/,6e-7,/,9e-7,/'
bad_case non_monotone_unloading "non_monotone_unloading.csv:16|increases after"
head -10 good.csv > too_few_points.csv
bad_case too_few_points "too_few_points.csv:2|has 9 rows|at least 10"

# Bad fracture files given to `material --fractures` (with the good plate
# tests): the same checks as `law --fractures`, at material time, before any
# FE run — file:line, column, the fix, exit 2, nothing in --out.
fheader='test_id,granule_diameter_m,fracture_force_N,fracture_approach_m'
good_fractures() { echo "$fheader"; echo "F1,1e-4,0.03,1.2e-5"; echo "F2,9e-5,0.025,1.1e-5"; echo "F3,1.12e-4,0.036,1.3e-5"; }
good_fractures > fractures_good.csv
bad_fracture_case() { refused "$1" "material --fractures" "$2" material --tests good.csv --fractures "$1.csv"; }
good_fractures | sed '1s/,fracture_approach_m$//; 2,$s/,[^,]*$//' > fractures_missing_column.csv
bad_fracture_case fractures_missing_column "fractures_missing_column.csv:1|fracture_approach_m|missing|The header must be"
good_fractures | sed '3s/,0.025,/,nan,/' > fractures_nan.csv
bad_fracture_case fractures_nan "fractures_nan.csv:3|fracture_force_N|not allowed|finite number"
good_fractures | sed '4s/,1.12e-4,/,-1.12e-4,/' > fractures_negative_diameter.csv
bad_fracture_case fractures_negative_diameter "fractures_negative_diameter.csv:4|granule_diameter_m|out of range"
good_fractures | sed '2s/,1.2e-5$/,-1.2e-5/' > fractures_negative_approach.csv
bad_fracture_case fractures_negative_approach "fractures_negative_approach.csv:2|fracture_approach_m|out of range"
# 3e-5 m on a 100 um granule is h/R = 0.6: past fem's h/R < 0.6 with the run's 2 % margin.
good_fractures | sed '2s/,1.2e-5$/,3e-5/' > fractures_too_deep.csv
bad_fracture_case fractures_too_deep "fractures_too_deep.csv:2|fracture_approach_m|h/R = 0.6|beyond what the FE plate run|Fix:"
good_fractures | head -2 > fractures_one_test.csv
bad_fracture_case fractures_one_test "fractures_one_test.csv|1 fracture tests|at least 2"
# The good fracture file is read too: the run gets to the FE start.
expect 2 "material --fractures: the good file is read, the FE start fails" "1 plate tests|cannot start the FE solver" -- \
  "$calibrate" material --tests good.csv --fractures fractures_good.csv --set fem.executable=/nonexistent/greenbody-fem \
  --out out_good_fractures
# all --fractures checks the file before the material step, the same way.
expect 2 "all --fractures: a fracture too deep is refused before any step" "fractures_too_deep.csv:2|Fix:" -- \
  "$calibrate" all --tests good.csv --fractures fractures_too_deep.csv --out out_all_too_deep
expect 0 "all --fractures: nothing in --out" "" -- bash -c "[ ! -e out_all_too_deep ]"

# The good file passes the reader: the run gets as far as starting the FE
# solver (which does not exist here), so its message is about that, not the file.
expect 2 "material: the good file is read, the FE start fails" "1 plate tests|cannot start the FE solver" -- \
  "$calibrate" material --tests good.csv --set fem.executable=/nonexistent/greenbody-fem --out out_good

# law --material: a material.toml that leaves a parameter of its model to
# fem's defaults (here only model and E: nu, sigma_y0, hardening, H would be
# 0.3, 5 MPa, ...) is refused before any FE run, naming the file, each
# missing key and the fix; exit 2, nothing in --out.
printf '[material]\nmodel = "j2"\nyoungs_modulus_Pa = 1e9\n' > material_incomplete.toml
refused material_incomplete "law --material" \
  "material_incomplete.toml|'poisson_ratio', 'hardening', 'yield_stress_Pa', 'hardening_modulus_Pa'|re-run \`greenbody-calibrate material\`" \
  law --material material_incomplete.toml --set fem.executable=/nonexistent/greenbody-fem
printf '[material]\nmodel = "deshpande_fleck"\nyoungs_modulus_Pa = 1e9\npoisson_ratio = 0.3\nyield_stress_Pa = 5e6\nhardening = "linear"\nhardening_modulus_Pa = 5e7\nyield_surface_alpha = 1.5\n' \
  > material_porous_incomplete.toml
refused material_porous_incomplete "law --material (porous)" \
  "material_porous_incomplete.toml|'initial_relative_density'|deshpande_fleck" \
  law --material material_porous_incomplete.toml --set fem.executable=/nonexistent/greenbody-fem
# The complete file is accepted: the run gets to the FE start.
printf '[material]\nmodel = "j2"\nyoungs_modulus_Pa = 1e9\npoisson_ratio = 0.3\nyield_stress_Pa = 5e6\nhardening = "linear"\nhardening_modulus_Pa = 5e7\n' \
  > material_complete.toml
expect 2 "law --material: the complete file is read, the FE start fails" "cannot start the FE solver" -- \
  "$calibrate" law --material material_complete.toml --set fem.executable=/nonexistent/greenbody-fem --out out_law_good
finish
