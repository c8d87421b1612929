#!/usr/bin/env bash
# usage: dem_cli.sh GREENBODY_DEM SCRATCH_DIR SOURCE_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup dem scratch src -- "$@"

expect 0 "--help lists the subcommands" "law-test|law-table" -- "$dem" --help
expect 0 "--version names tool and revision" "greenbody-dem|git" -- "$dem" --version
for sub in law-test law-table; do
  expect 0 "$sub --print-defaults documents every table" "[law]|[pair]|family|# " -- "$dem" $sub --print-defaults
  "$dem" $sub --print-defaults > "defaults_$sub.toml"
  expect 0 "$sub: its documented defaults load back and run" "" -- "$dem" $sub "defaults_$sub.toml" --out "out_$sub"
  expect 0 "$sub: the effective configuration is written to the output" "" -- test -s "out_$sub/effective_case.toml"
  expect 0 "$sub: the effective configuration loads back" "" -- "$dem" $sub "out_$sub/effective_case.toml" --out "again_$sub"
done
for c in "$src"/examples/law_test/hertz_mindlin.toml "$src"/examples/law_test/elastic_plastic_adhesive.toml; do
  expect 0 "example $(basename "$c") runs" "law-test" -- "$dem" law-test "$c" --out "out_$(basename "$c" .toml)"
done

# -- bad case files: file, line, key and the fix in the message, exit code 2
printf '[law]\nfamily = "hertz_mindlin"\nyoung_modulus_Pa = 1e9\n' > unknown_key.toml
expect 2 "unknown key: file:line, key, suggestion" "unknown_key.toml:3|law.young_modulus_Pa|youngs_modulus_Pa" -- \
  "$dem" law-test unknown_key.toml --out bad1
expect 1 "a failed run leaves no output behind" "" -- test -e bad1/law_test.csv
printf '[law]\nrestitution = "half"\n' > wrong_type.toml
expect 2 "wrong type" "wrong_type.toml:2|law.restitution|string" -- "$dem" law-test wrong_type.toml --out bad2
printf '[law]\nrestitution = 1.5\n' > out_of_range.toml
expect 2 "out of range" "out_of_range.toml:2|law.restitution|1" -- "$dem" law-test out_of_range.toml --out bad3
printf '[law]\nfamily = "plastic"\n' > bad_choice.toml
expect 2 "not one of the choices" "bad_choice.toml:2|law.family|hertz_mindlin" -- "$dem" law-test bad_choice.toml --out bad4
printf '[law\nfamily = 1\n' > syntax.toml
expect 2 "TOML syntax error" "syntax.toml:1" -- "$dem" law-test syntax.toml --out bad5
expect 2 "--set of an unknown key" "--set|pair.radius" -- "$dem" law-test --set pair.radius=1 --out bad6
expect 2 "a key that does not apply to the family" "law.yield_stress_Pa|does not apply|hertz_mindlin" -- \
  "$dem" law-test --set law.family=hertz_mindlin --set law.yield_stress_Pa=1e6 --out bad7
expect 2 "mismatched waypoint lists" "program.tangential_over_R|waypoints" -- \
  "$dem" law-test --set "program.tangential_over_R=[0, 1]" --out bad8
expect 2 "tabulated law without a file" "law.file|contact_law.h5" -- "$dem" law-test --set law.family=tabulated --out bad9
expect 2 "tabulated law, file missing" "missing.h5" -- \
  "$dem" law-test --set law.family=tabulated --set law.file=missing.h5 --out bad10
echo "not hdf5" > fake.h5
expect 2 "tabulated law, not an HDF5 file" "fake.h5" -- \
  "$dem" law-test --set law.family=tabulated --set law.file=fake.h5 --out bad11
expect 2 "law-table refuses the tabulated family" "law.family|analytic preset" -- \
  "$dem" law-table --set law.family=tabulated --set law.file=x.h5 --out bad12

# -- output that cannot be written: exit code 3, the path in the message
echo "a file" > not_a_dir
expect 3 "--out under a regular file" "not_a_dir" -- "$dem" law-test --out not_a_dir/sub
expect 0 "an unwritable --out leaves earlier results intact" "" -- test -s out_law-test/law_test.csv

# -- the tabulated family reads what law-table wrote
expect 0 "law-table writes contact_law.h5" "law-table" -- "$dem" law-table --out table
expect 0 "tabulated law-test on it" "tabulated" -- \
  "$dem" law-test --set law.family=tabulated --set law.file="$scratch/table/contact_law.h5" --out tab

# -- law provenance: a compact records the sha256 of its law file; a crush --from it refuses (exit 2) a law
#    file whose bytes changed since, naming both files and hashes and the fix; the same bytes pass
small=(--set fill.count=60 --set die.radius_m=2.2e-4 --set fill.settle_min_steps=300 --set fill.settle_max_steps=3000
       --set compact.target_relative_density=0.45 --set compact.hold_min_steps=300 --set compact.hold_max_steps=1000
       --set unload.settle_min_steps=300 --set unload.settle_max_steps=1000 --set eject.settle_min_steps=300
       --set eject.settle_max_steps=1000 --set eject.steps=300 --set run.report_every=0)
cp table/contact_law.h5 law_a.h5
cp table/contact_law.h5 law_kept.h5
sha_a=$(sha256sum law_a.h5 | cut -d' ' -f1)
expect 0 "compact on a tabulated law" "compact: wrote" -- \
  "$dem" compact "${small[@]}" --set law.family=tabulated --set law.file="$scratch/law_a.h5" --out prov
expect 0 "... summary.json records the law file and its sha256" "law_a.h5|$sha_a" -- cat prov/summary.json
expect 0 "crush from it with the unchanged law starts" "stopped after step" -- \
  "$dem" crush --from prov --out prov_same --stop-after-steps 1
expect 0 "another valid law" "law-table" -- "$dem" law-table --set law.youngs_modulus_Pa=2e9 --out table2
cp table2/contact_law.h5 law_a.h5
sha_b=$(sha256sum law_a.h5 | cut -d' ' -f1)
expect 2 "crush refuses the swapped law: both files, both hashes, the fix" \
  "prov/state/eject.ckpt|law_a.h5|$sha_a|$sha_b|greenbody-dem compact" -- \
  "$dem" crush --from prov --out prov_swapped --stop-after-steps 1
expect 1 "... and leaves no effective_case.toml" "" -- test -e prov_swapped/effective_case.toml
cp law_kept.h5 law_a.h5
expect 0 "the same bytes back: accepted" "stopped after step" -- \
  "$dem" crush --from prov --out prov_back --stop-after-steps 1

finish
