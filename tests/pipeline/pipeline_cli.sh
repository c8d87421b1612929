#!/usr/bin/env bash
# `greenbody run` end to end on the tiny pipeline (analytic preset law, 100
# granules, one density, both crush directions): schema errors, a full run to
# the report, a rerun that reuses every stage, SIGTERM and SIGKILL mid-run and
# a rerun giving the same summary numbers, an unwritable --out.
# usage: pipeline_cli.sh GREENBODY SCRATCH_DIR SOURCE_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../cli/cli_lib.sh"
cli_setup gb scratch src -- "$@"
tiny="$src/tests/pipeline/tiny_pipeline.toml"

expect 0 "--help names the run subcommand" "run" -- "$gb" --help
expect 0 "--print-defaults documents the pipeline and the pass-through tables" \
  "[pipeline]|relative_densities|[law]|source|[dem.fill]|[dem_crush.crush]" -- "$gb" run --print-defaults
"$gb" run --print-defaults > defaults.toml
expect 0 "the documented defaults load back" "" -- \
  "$gb" run defaults.toml --set law.source=preset --set "pipeline.relative_densities=[]" --set report.make=false \
  --out defaults_run --no-echo
expect 0 "... as the same configuration" "" -- cmp <(grep -v '^#' defaults_run/effective_case.toml) \
  <("$gb" run --set law.source=preset --set "pipeline.relative_densities=[]" --set report.make=false --out defaults_run2 \
    --no-echo && grep -v '^#' defaults_run2/effective_case.toml)

# -- schema errors: file:line and key, exit 2, nothing run
printf '[pipeline]\nrelative_density = [0.5]\n' > unknown_key.toml
expect 2 "unknown pipeline key: file:line, key, suggestion" "unknown_key.toml:2|pipeline.relative_density|relative_densities" -- \
  "$gb" run unknown_key.toml --out bad1
printf '[law]\nsource = "preset"\n[dem.fill]\ncont = 100\n' > unknown_pass.toml
expect 2 "unknown pass-through key" "unknown_pass.toml:4|dem.fill.cont|count" -- "$gb" run unknown_pass.toml --out bad2
printf '[law]\nsource = "preset"\n[dem.fill]\ncount = "many"\n' > wrong_type.toml
expect 2 "wrong type of a pass-through key" "wrong_type.toml:4|dem.fill.count|string" -- "$gb" run wrong_type.toml --out bad3
printf '[pipeline]\nrelative_densities = 0.5\n' > wrong_type2.toml
expect 2 "wrong type of a pipeline key" "wrong_type2.toml:2|pipeline.relative_densities" -- "$gb" run wrong_type2.toml --out bad4
expect 2 "bad --set" "dem.fill.count" -- "$gb" run "$tiny" --set dem.fill.count=x --out bad5
expect 2 "two densities in one stage folder" "pipeline.relative_densities|compact_D050" -- \
  "$gb" run "$tiny" --set "pipeline.relative_densities=[0.5, 0.501]" --out bad6
expect 1 "a schema error runs nothing" "" -- test -e bad1/pipeline.json

# -- the tiny pipeline end to end, then a rerun that reuses every stage
start=$(date +%s)
expect 0 "tiny pipeline runs end to end" "compact_D050: finished|crush_D050_axial: finished|report/index.html" -- \
  "$gb" run "$tiny" --out ref --no-echo
echo "     (took $(( $(date +%s) - start )) s)"
expect 0 "index.html has the strength table" "strength [Pa]|crush_D050_diametral|compact_D050" -- cat ref/report/index.html
expect 0 "summary.csv has the numbers" "crush_D050_axial.axial_strength_Pa,|crush_D050_diametral.diametral_strength_Pa,|compact_D050.spring_back_axial," -- \
  cat ref/report/summary.csv
expect 0 "the figures exist" "" -- test -s ref/report/compaction.png -a -s ref/report/crush.png -a -s ref/report/strength.png
expect 0 "rerun skips every stage" "compact_D050: finished earlier|crush_D050_axial: finished earlier|crush_D050_diametral: finished earlier" -- \
  "$gb" run "$tiny" --out ref --no-echo
expect 1 "rerun ran no tool" "" -- grep -q "running greenbody" <("$gb" run "$tiny" --out ref --no-echo 2>&1)
expect 0 "stage.json records the reuse" '"skipped": true|"status": "finished"' -- cat ref/report/../pipeline.json
cp -r ref changed
expect 0 "a changed crush input reruns the crushes only" "crush_D050_axial: running|compact_D050: finished earlier" -- \
  "$gb" run "$tiny" --set dem_crush.crush.platen_speed_m_per_s=0.04 --out changed --no-echo

# -- stages run two at a time by default (pipeline.jobs = 2): one at a time gives the same numbers
expect 0 "pipeline.jobs = 1 runs the stages one by one" "crush_D050_axial: finished|report/index.html" -- \
  "$gb" run "$tiny" --set pipeline.jobs=1 --out serial --no-echo
expect 0 "... with the same summary as two at a time" "" -- cmp ref/report/summary.csv serial/report/summary.csv
expect 0 "side by side, the tools' progress lines name their stage" "crush_D050_axial | |crush_D050_diametral | " -- \
  "$gb" run "$tiny" --set dem_crush.crush.platen_speed_m_per_s=0.045 --out changed

# -- killed mid-run (SIGTERM, then SIGKILL) in each DEM stage kind, rerun: the same summary numbers
kill_mid_run() {  # kill_mid_run SIGNAL DIR STAGE PATTERN: start a run, kill it once STAGE's log shows PATTERN
  local sig=$1 dir=$2 stage=$3 pattern=$4
  "$gb" run "$tiny" --out "$dir" --no-echo > "$dir.log" 2>&1 &
  local pid=$!
  for _ in $(seq 1 6000); do  # up to 5 min: the stages before STAGE run first (slow under ASan)
    grep -q "$pattern" "$dir/$stage/log.txt" 2>/dev/null && break
    sleep 0.05
  done
  kill -s "$sig" "$pid"
  wait "$pid"
  echo $? > "$dir.rc"
  sleep 0.5  # the child dies with the pipeline (PR_SET_PDEATHSIG)
}
killed_and_rerun() {  # killed_and_rerun STAGE PATTERN TOOL: SIGTERM, then SIGKILL, while STAGE runs
  local stage=$1 pattern=$2 tool=$3 term=term_$1 kill=killed_$1
  kill_mid_run TERM "$term" "$stage" "$pattern"
  expect 0 "SIGTERM stops the run (exit 143) with $stage unfinished" '"status": "running"' -- \
    bash -c "test \"\$(cat $term.rc)\" = 143 && cat $term/$stage/stage.json"
  expect 0 "SIGTERM in $stage: no report of a half run" "" -- test ! -e "$term/report/summary.csv"
  expect 0 "rerun after SIGTERM in $stage finishes" "$stage: running|report/index.html" -- \
    "$gb" run "$tiny" --out "$term" --no-echo
  expect 0 "after SIGTERM in $stage: the same summary as the uninterrupted run" "" -- \
    cmp ref/report/summary.csv "$term/report/summary.csv"

  kill_mid_run KILL "$kill" "$stage" "$pattern"
  expect 0 "SIGKILL leaves $stage unfinished" '"status": "running"' -- cat "$kill/$stage/stage.json"
  expect 0 "no orphan tool keeps running after SIGKILL in $stage" "" -- \
    bash -c "! pgrep -f '[g]reenbody-dem $tool .*$kill/cases' > /dev/null"
  expect 0 "rerun --resume after SIGKILL in $stage continues from the checkpoint" "$stage: resuming|report/index.html" -- \
    "$gb" run "$tiny" --out "$kill" --resume --no-echo
  expect 0 "after SIGKILL in $stage: the same summary as the uninterrupted run" "" -- \
    cmp ref/report/summary.csv "$kill/report/summary.csv"
}
killed_and_rerun compact_D050 "compact  step" compact
killed_and_rerun crush_D050_axial "crush axial .*step  *3000 " crush

# -- unwritable --out: exit 3, earlier results intact
cp ref/report/summary.csv summary_before.csv
expect 3 "--out under a regular file" "index.html" -- "$gb" run "$tiny" --out ref/report/index.html/sub --no-echo
expect 0 "earlier results intact" "" -- cmp summary_before.csv ref/report/summary.csv
if [[ $EUID -ne 0 ]]; then
  chmod a-w ref
  expect 3 "read-only --out" "ref" -- "$gb" run "$tiny" --set dem.fill.seed=4 --out ref --no-echo
  chmod u+w ref
  expect 0 "read-only --out: earlier results intact" "" -- cmp summary_before.csv ref/report/summary.csv
fi
# -- law.source = "calibrate" through greenbody-calibrate all with the stand-in FE solver of the
#    calibrate tests (closed-form, seconds): material + law fit, the DEM on the tabulated law, the report
if [[ -x "$(dirname "$gb")/greenbody-calibrate" ]]; then
  data="../../examples/powder_A/granule_tests"  # relative to the pipeline file
  expect 0 "calibrated pipeline: calibrate, then compact on the tabulated law" "calibrate: finished|compact_D050: finished" -- \
    "$gb" run "$tiny" --set law.source=calibrate --set "inputs.plate_tests=\"$data/plate_tests.csv\"" \
    --set "inputs.pulloff=\"$data/pulloff.csv\"" --set "inputs.fractures=\"$data/fractures.csv\"" \
    --set "calibrate.fem.executable=\"$src/tests/calibrate/fake_fem.py\"" --set calibrate.fit.max_iterations=3 \
    --set calibrate.runs.count=3 --set calibrate.runs.holdout=false --set calibrate.bond.energy_J_per_m2=2.0 --set "pipeline.directions=[]" \
    --out calibrated --no-echo
  expect 0 "calibrated pipeline: the compaction used the calibrated law" 'family = "tabulated"|calibrate/law/contact_law.h5' -- \
    cat calibrated/cases/compact_D050.toml
  expect 0 "calibrated pipeline: parameters with standard errors, fit residuals, both fit figures" \
    "youngs_modulus_Pa|standard error|bond_strength_Pa|weibull_modulus|RMS load|plate_fit.png|law_fit.png" -- cat calibrated/report/report.md
  expect 0 "calibrated pipeline: the figures exist" "" -- test -s calibrated/report/plate_fit.png -a -s calibrated/report/law_fit.png
else
  echo "skip calibrated pipeline: no greenbody-calibrate next to $gb"
fi

# -- a greenbody-dem without `crush`: those stages are "not available", the rest and the report run
mkdir -p fake_bin
cp "$gb" fake_bin/greenbody
cp "$src/tests/pipeline/fake_dem_without_crush.sh" fake_bin/greenbody-dem
printf '[law]\nsource = "preset"\n[pipeline]\nrelative_densities = [0.5]\n' > no_crush.toml
expect 0 "no crush subcommand: crush stages not available, exit 0" "crush_D050_axial: not available|report/index.html" -- \
  fake_bin/greenbody run no_crush.toml --out no_crush --no-echo
expect 0 "the report says which stages did not run" "Stage not run: crush_D050_axial (status not_available|compact_D050" -- \
  cat no_crush/report/report.md
finish
