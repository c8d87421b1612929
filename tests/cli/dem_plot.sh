#!/usr/bin/env bash
# usage: dem_plot.sh GREENBODY_DEM SCRATCH_DIR SOURCE_DIR
# scripts/plot_dem_runs.py on a tiny compaction and its two crushes: the three
# PNGs and runs.csv (densities, strengths = the summaries'), bad run folders
# exit 2, an unwritable --out exit 3; and a bad fill size table exits 2 naming
# the file and line.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup dem scratch src -- "$@"
plot=(/usr/bin/python3 "$src/scripts/plot_dem_runs.py")

tiny=(--set fill.count=120 --set die.radius_m=2.8e-4 --set fill.settle_min_steps=300 --set fill.settle_max_steps=1500
      --set compact.target_relative_density=0.45 --set compact.hold_min_steps=200 --set compact.hold_max_steps=500
      --set eject.steps=300 --set run.report_every=0)
expect 0 "tiny compaction" "" -- "$dem" compact "${tiny[@]}" --out c
for d in axial diametral; do
  expect 0 "tiny crush $d" "" -- "$dem" crush --set crush.direction=$d --set crush.max_strain=0.05 \
    --set crush.platen_speed_m_per_s=0.05 --set run.report_every=0 --from c --out "x_$d"
done
expect 0 "plot the three runs" "compaction.png|crush.png|strength.png|runs.csv" -- "${plot[@]}" c x_axial x_diametral --out plots
for f in compaction crush strength; do
  expect 0 "$f.png is a PNG" "" -- bash -c "head -c 8 plots/$f.png | od -An -c | grep -q 'P   N   G'"
done
# runs.csv: one row per run; a crush's density is its compaction's density after ejection, its strength the summary's.
expect 0 "runs.csv rows match the summaries" "" -- /usr/bin/python3 - <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open("plots/runs.csv")))
assert len(rows) == 3, rows
D = json.load(open("c/summary.json"))["eject_relative_density"]
for r in rows[1:]:
    s = json.load(open("x_%s/summary.json" % r["direction"]))
    assert float(r["relative_density"]) == D, (r, D)
    assert float(r["strength_Pa"]) == s["%s_strength_Pa" % r["direction"]], r
PY
expect 0 "compactions alone: only the compaction curve" "compaction.png|strength.png not written" -- \
  "${plot[@]}" c --out plots_c
expect 0 "... and no crush figure" "" -- test ! -e plots_c/crush.png
expect 2 "a folder that is no run" "plot_dem_runs: error|neither compaction.csv" -- "${plot[@]}" c "$scratch" --out bad
expect 2 "a missing folder" "no_such_run: not a directory" -- "${plot[@]}" no_such_run --out bad
touch not_a_dir
expect 3 "an unwritable --out" "plot_dem_runs: error|not_a_dir" -- "${plot[@]}" c --out not_a_dir/plots

# -- the fill's size table (powder.size_distribution = "table")
printf 'diameter_m,cumulative_number_fraction\n40e-6,0\n90e-6,0.7\n70e-6,1\n' > bad_sizes.csv
expect 2 "a size table with diameters out of order" "bad_sizes.csv:4|diameter_m|increasing" -- \
  "$dem" compact "${tiny[@]}" --set 'stages.run=["fill"]' --set 'powder.size_distribution="table"' \
  --set "powder.size_table=\"$scratch/bad_sizes.csv\"" --out t_bad
printf 'diameter_m,cumulative_number_fraction\n40e-6,0\n90e-6,0.7\n130e-6,1\n' > sizes.csv
expect 0 "a good size table fills" "" -- "$dem" compact "${tiny[@]}" --set 'stages.run=["fill"]' \
  --set 'powder.size_distribution="table"' --set "powder.size_table=\"$scratch/sizes.csv\"" --out t_good

finish
