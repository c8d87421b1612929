#!/usr/bin/env bash
# usage: fem_inapplicable_keys.sh GREENBODY_FEM SCRATCH_DIR SOURCE_DIR
# Every rule of fem/case.cpp reject_inapplicable_keys: a key given (in the file
# or by --set, other than its documented default) that does not apply is an
# input error (exit 2) naming the file, the key, why and the fix; all such keys
# of a case are listed at once; a key at its default (as effective_case.toml
# lists every key) and the shipped cases stay valid. Validation only (--dry-run).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup fem scratch src -- "$@"

# reject NAME KEY "FIX" TOML : the case TOML (a file NAME.toml) is refused for KEY
reject() {
  local name=$1 key=$2 fix=$3 toml=$4
  printf '%b' "$toml" > "$name.toml"
  expect 2 "$name: '$key' rejected" "$name.toml: key '$key': does not apply to|remove it|$fix" -- \
    "$fem" "$name.toml" --dry-run --out "out_$name"
  expect 0 "$name: no output directory left" "" -- test ! -e "out_$name/effective_case.toml"
}

# porous-granule keys with another model
reject j2_alpha material.yield_surface_alpha 'material.model = "deshpande_fleck"' \
  '[material]\nmodel = "j2"\nyield_surface_alpha = 2.0\n'
reject j2_density material.initial_relative_density 'material.model = "deshpande_fleck"' \
  '[material]\nmodel = "j2"\ninitial_relative_density = 0.6\n'
# plasticity keys with the elastic model
reject elastic_yield material.yield_stress_Pa 'material.model = "j2"' \
  '[material]\nmodel = "elastic"\nyield_stress_Pa = 7e6\n'
reject elastic_hardening material.hardening_modulus_Pa 'material.model = "j2"' \
  '[material]\nmodel = "elastic"\nhardening_modulus_Pa = 5e7\n'
reject elastic_law material.hardening 'material.model = "j2"' \
  '[material]\nmodel = "elastic"\nhardening = "power"\n'
# keys of another hardening law
reject linear_eps0 material.hardening_eps0 'material.hardening = "power"' \
  '[material]\nhardening = "linear"\nhardening_eps0 = 0.02\n'
reject linear_exponent material.hardening_exponent 'material.hardening = "power"' \
  '[material]\nhardening = "linear"\nhardening_exponent = 4\n'
reject power_modulus material.hardening_modulus_Pa 'material.hardening = "linear"' \
  '[material]\nhardening = "power"\nhardening_modulus_Pa = 5e7\n'
reject linear_table material.hardening_table_sigma_Pa 'material.hardening = "table"' \
  '[material]\nhardening = "linear"\nhardening_table_sigma_Pa = [5e6, 6e6]\n'
reject table_yield material.yield_stress_Pa "the table's first stress" \
  '[material]\nhardening = "table"\nyield_stress_Pa = 7e6\nhardening_table_eps_p = [0.0, 0.1]\nhardening_table_sigma_Pa = [5e6, 6e6]\n'
# geometry
reject disk_height geometry.cylinder_height_m 'geometry.mesh = "cylinder"' \
  '[geometry]\nmesh = "quarter_disk"\ncylinder_height_m = 1e-4\n'
reject cylinder_pole geometry.pole_refinements 'geometry.mesh = "quarter_disk"' \
  '[geometry]\nmesh = "cylinder"\npole_refinements = 2\n'
reject no_pole_zone geometry.pole_zone_over_R 'geometry.pole_refinements > 0' \
  '[geometry]\npole_zone_over_R = 0.5\n'
# friction: the stick stiffness without friction
reject pair_tangential contact.tangential_penalty 'contact.kind = "plate" with contact.friction > 0' \
  '[contact]\nkind = "granule_pair"\ntangential_penalty = 2.0\n'
reject plate_no_friction contact.tangential_penalty 'contact.friction > 0' \
  '[contact]\nkind = "plate"\nfriction = 0.0\ntangential_penalty = 2.0\n'
# bond keys without a bond
reject no_bond_energy bond.separation_energy_J_m2 'bond.strength_Pa > 0' \
  '[bond]\nseparation_energy_J_m2 = 1.0\n'
reject no_bond_steps bond.tension_steps 'bond.strength_Pa > 0' \
  '[bond]\nstrength_Pa = 0.0\ntension_steps = 10\n'
# reloading without unloading
reject no_unload_reload loading.reload 'loading.unload = true' \
  '[loading]\nunload = false\nreload = true\n'

# --set is checked the same way (the message names the case file)
expect 2 "--set: a porous key with J2" "case.toml: key 'material.yield_surface_alpha': does not apply to material.model = \"j2\"" -- \
  bash -c "printf '[material]\nmodel = \"j2\"\n' > case.toml && '$fem' case.toml --set material.yield_surface_alpha=3 --dry-run --out o1"
# all inapplicable keys of a case are listed at once, one line each
printf '[material]\nmodel = "j2"\nyield_surface_alpha = 2.0\nhardening_eps0 = 0.02\n[bond]\ntension_steps = 10\n' > three.toml
expect 2 "three inapplicable keys listed together" \
  "key 'material.yield_surface_alpha'|key 'material.hardening_eps0'|key 'bond.tension_steps'" -- \
  "$fem" three.toml --dry-run --out o2
lines=$("$fem" three.toml --dry-run --out o3 2>&1 | grep -c "does not apply")
expect 0 "one error line per key (3)" "" -- test "$lines" -eq 3
# the same keys where they apply are accepted
printf '[material]\nmodel = "deshpande_fleck"\nyield_surface_alpha = 2.0\ninitial_relative_density = 0.6\nhardening = "power"\nhardening_eps0 = 0.02\n[contact]\nkind = "plate"\nfriction = 0.3\ntangential_penalty = 2.0\n[geometry]\npole_refinements = 1\npole_zone_over_R = 0.3\n' > applies.toml
expect 0 "the keys where they apply load" "" -- "$fem" applies.toml --dry-run --out o4
# a key at its documented default is tolerated: the effective_case.toml of a
# J2 run lists every key (the porous and bond ones at their defaults) and
# loads back; so does a porous key --set to its default
expect 0 "a J2 case validates" "" -- "$fem" --set material.model=j2 --dry-run --out o5
expect 0 "its effective_case.toml (every key) loads back" "" -- "$fem" o5/effective_case.toml --dry-run --out o6
expect 0 "a porous key at its default with J2 is tolerated" "" -- \
  "$fem" --set material.model=j2 --set material.yield_surface_alpha=1.5 --dry-run --out o7
expect 2 "the porous example run as J2 with a non-default alpha is refused" "material.yield_surface_alpha" -- \
  "$fem" "$src/examples/granule/plate_porous.toml" --set material.model=j2 --set material.yield_surface_alpha=2 \
  --dry-run --out o8
shopt -s nullglob
for f in "$src"/fem/cases/*.toml "$src"/examples/granule/*.toml; do
  expect 0 "shipped $(basename "$f") is valid" "" -- "$fem" "$f" --dry-run --out "ok_$(basename "$f" .toml)"
done
finish
