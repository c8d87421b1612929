#!/usr/bin/env bash
# usage: dem_examples.sh GREENBODY_DEM SCRATCH_DIR SOURCE_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup dem scratch src -- "$@"

# -- every example case loads
for c in "$src"/examples/powder_*/compact*.toml; do
  expect 0 "example $(basename "$(dirname "$c")")/$(basename "$c") loads" "case valid" -- "$dem" compact "$c" --dry-run --out dry
done
for c in "$src"/examples/powder_*/crush*.toml; do
  expect 0 "example $(basename "$(dirname "$c")")/$(basename "$c") loads" "case valid" -- "$dem" crush "$c" --dry-run --out dry
done
for sub in compact crush; do
  "$dem" $sub --print-defaults > "defaults_$sub.toml"
  expect 0 "$sub: its documented defaults load back" "case valid" -- "$dem" $sub "defaults_$sub.toml" --dry-run --out dry
done

# -- a tiny compaction and both crushes, end to end
tiny=(--set fill.count=120 --set die.radius_m=2.8e-4 --set fill.settle_min_steps=300 --set fill.settle_max_steps=2000
      --set compact.target_relative_density=0.45 --set compact.hold_min_steps=300 --set compact.hold_max_steps=1000
      --set eject.steps=500 --set run.report_every=1000)
expect 0 "compact runs and reports progress" "compact|step|ETA|state" -- "$dem" compact "${tiny[@]}" --out c
expect 0 "compact writes the state at the end of every stage" "" -- \
  test -s c/state/fill.ckpt -a -s c/state/compact.ckpt -a -s c/state/unload.ckpt -a -s c/state/eject.ckpt
for d in axial diametral; do
  expect 0 "crush $d runs" "crush $d|peak|strength" -- \
    "$dem" crush --set crush.direction=$d --set crush.max_strain=0.1 --set crush.platen_speed_m_per_s=0.05 \
    --set run.report_every=1000 \
    --set run.vtu_every=2000 --from c --out "x_$d"
  expect 0 "crush $d writes its curve, summary and VTU series" "" -- \
    test -s "x_$d/crush_$d.csv" -a -s "x_$d/summary.json" -a -s "x_$d/particles.pvd" -a -s "x_$d/contacts.pvd"
done
expect 0 "compact stops at a step with a checkpoint" "stopped|--resume" -- \
  "$dem" compact "${tiny[@]}" --stop-after-steps 1500 --out r
expect 0 "and resumes" "resume" -- "$dem" compact "${tiny[@]}" --resume --out r
expect 0 "the resumed curve equals the uninterrupted one" "" -- cmp r/compaction.csv c/compaction.csv

# -- bad input: exit code 2, file/key in the message
expect 2 "crush without --from" "--from" -- "$dem" crush --out bad1
expect 2 "crush from a directory that holds no compact" "missing_dir|effective_case.toml" -- \
  "$dem" crush --from missing_dir --out bad2
expect 2 "a direction that does not exist" "crush.direction|axial" -- "$dem" crush --set crush.direction=sideways --from c --out bad3
expect 2 "resume with another case" "another case" -- "$dem" compact "${tiny[@]}" --set fill.seed=7 --resume --out r
expect 2 "resume without a checkpoint" "last.ckpt" -- "$dem" compact "${tiny[@]}" --resume --out empty
"$dem" compact "${tiny[@]}" --set 'stages.run=["fill"]' --out fill_only > /dev/null 2>&1
expect 2 "a compact run that did not eject" "eject.ckpt" -- "$dem" crush --from fill_only --out bad4

finish
