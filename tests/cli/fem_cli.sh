#!/usr/bin/env bash
# usage: fem_cli.sh GREENBODY_FEM SCRATCH_DIR SOURCE_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup fem scratch src -- "$@"

expect 0 "--help" "--print-defaults|--set|--out" -- "$fem" --help
expect 0 "--version names tool and revision" "greenbody-fem|git" -- "$fem" --version
expect 0 "--print-defaults documents every table" "[geometry]|[material]|[contact]|[loading]|h_max_over_R" -- "$fem" --print-defaults
"$fem" --print-defaults > defaults.toml
expect 0 "the documented defaults load back" "" -- "$fem" defaults.toml --dry-run --out d1
expect 0 "the effective configuration loads back" "" -- "$fem" d1/effective_case.toml --dry-run --out d2
printf '[material]\nyoung_modulus_Pa = 1e9\n' > unknown.toml
expect 2 "unknown key: file:line, key, suggestion" "unknown.toml:2|material.young_modulus_Pa|youngs_modulus_Pa" -- \
  "$fem" unknown.toml --dry-run --out bad1
expect 2 "out of range" "loading.h_max_over_R|0.6" -- "$fem" --set loading.h_max_over_R=0.9 --dry-run --out bad2
expect 2 "friction on the frictionless symmetry plane" "contact.friction|plate" -- \
  "$fem" --set contact.friction=0.3 --dry-run --out bad3
expect 2 "a hardening table that does not start at 0" "hardening_table_eps_p" -- \
  "$fem" --set material.hardening=table --set "material.hardening_table_eps_p=[0.1, 0.2]" \
  --set "material.hardening_table_sigma_Pa=[5e6, 6e6]" --dry-run --out bad4
echo "a file" > not_a_dir
expect 3 "--out under a regular file" "not_a_dir" -- "$fem" --dry-run --out not_a_dir/x
# A short real run: summary.json records the tool, its revision and the sha256
# of the effective case it ran (the one in effective_case.toml).
expect 0 "a short coarse run" "" -- "$fem" --set loading.h_max_over_R=0.01 --set loading.load_steps=3 \
  --set geometry.refinement=coarse --out run1
sha=$(sed -n 's/^# case_sha256: \([0-9a-f]*\).*/\1/p' run1/effective_case.toml)
expect 0 "summary.json: tool, revision and the effective case's sha256" \
  "\"tool\": \"greenbody-fem\"|\"git_revision\": |\"case_sha256\": \"$sha\"" -- cat run1/summary.json
[[ ${#sha} -eq 64 ]] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL no sha256 in run1/effective_case.toml"; }
finish
