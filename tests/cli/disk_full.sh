#!/usr/bin/env bash
# Disk full under --out: every write to a file under a path prefix fails with
# ENOSPC after N bytes (tests/support/enospc_shim.c, LD_PRELOAD). Each case
# checks exit code 3, a message that names the file and the reason, that the
# results of the earlier run are byte-for-byte unchanged, and that no
# half-written file or temporary is left behind.
# usage: disk_full.sh GREENBODY SHIM SCRATCH_DIR SOURCE_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup gb shim scratch src -- "$@"
dem="$(dirname "$gb")/greenbody-dem"
scratch=$(pwd -P)  # the shim compares resolved paths
tiny="$src/tests/pipeline/tiny_pipeline.toml"

full_disk() {  # full_disk PREFIX BYTES command...: run with writes under PREFIX failing after BYTES bytes
  local prefix=$1 bytes=$2
  shift 2
  # Under ASan (make sanitize) the preloaded shim comes before the ASan runtime,
  # which ASan refuses by default; the shim only forwards write/fsync, so the
  # order does not matter to it.
  GREENBODY_ENOSPC_PREFIX=$prefix GREENBODY_ENOSPC_AFTER_BYTES=$bytes \
    ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0" LD_PRELOAD=$shim "$@"
}
no_temporaries() { ! find "$@" -name '*.tmp-*' | grep -q .; }

# -- the shim itself: it must fail writes under the prefix and only there, or the checks below prove nothing
#    (dd writes with write(2); bash's own echo would go through glibc's internal stdio calls, unseen)
mkdir -p shim_check
expect 1 "shim: a write under the prefix fails with ENOSPC" "No space left on device" -- \
  full_disk "$scratch/shim_check/full" 0 dd if=/dev/zero of=shim_check/full.bin bs=10 count=1 status=none
expect 0 "shim: a write elsewhere succeeds" "" -- \
  full_disk "$scratch/shim_check/full" 0 dd if=/dev/zero of=shim_check/other.bin bs=10 count=1 status=none
expect 1 "shim: the bytes that fit are written, then ENOSPC" "No space left on device" -- \
  full_disk "$scratch/shim_check/part" 5 dd if=/dev/zero of=shim_check/part.bin bs=10 count=1 status=none
expect 0 "shim: ... 5 of the 10 bytes are in the file" "" -- test "$(stat -c %s shim_check/part.bin)" = 5

# -- greenbody-dem: a reference run, then the same run into the same --out with the disk full
#    part-way through compaction.csv (the streamed curve, written after the run)
printf '[law]\nfamily = "elastic_plastic_adhesive"\n[die]\nradius_m = 2.5e-4\n[fill]\ncount = 100\nseed = 3\nsettle_max_steps = 5000\n[eject]\nsteps = 2000\n[compact]\ntarget_relative_density = 0.5\n' > compact.toml
expect 0 "dem: reference compaction" "" -- "$dem" compact compact.toml --out dem_out
cp -r dem_out dem_before
expect 3 "dem: disk full in compaction.csv: exit 3, names the file and ENOSPC" \
  "dem_out/compaction.csv|No space left on device" -- \
  full_disk "$scratch/dem_out/compaction.csv" 4096 "$dem" compact compact.toml --set fill.seed=4 --out dem_out
expect 0 "dem: the earlier compaction.csv and summary.json are intact" "" -- \
  bash -c "cmp dem_before/compaction.csv dem_out/compaction.csv && cmp dem_before/summary.json dem_out/summary.json"
expect 0 "dem: no temporary file left" "" -- no_temporaries dem_out
expect 3 "dem: disk full from the first byte: exit 3 before any stepping" "dem_out2/effective_case.toml|No space left on device" -- \
  full_disk "$scratch/dem_out2" 0 "$dem" compact compact.toml --out dem_out2
expect 0 "dem: ... and nothing half-written" "" -- no_temporaries dem_out2
expect 1 "dem: ... no summary.json" "" -- test -e dem_out2/summary.json

# -- the pipeline: a reference run, then reruns that change the crush input (the crush stages rerun)
#    with the disk full at three places
expect 0 "pipeline: reference run" "report/index.html" -- "$gb" run "$tiny" --out ref --no-echo
cp -r ref before
changed=(--set dem_crush.crush.platen_speed_m_per_s=0.04)
intact() {  # the results of the reference run that the failed rerun must not have touched
  for f in pipeline.json compact_D050/summary.json compact_D050/compaction.csv compact_D050/stage.json; do
    cmp "before/$f" "ref/$f" || return 1
  done
}
expect 3 "pipeline: its own pipeline.json cannot be written: exit 3, names it" "ref/pipeline.json|No space left on device" -- \
  full_disk "$scratch/ref/pipeline.json" 0 "$gb" run "$tiny" "${changed[@]}" --out ref --no-echo
expect 0 "pipeline: ... earlier results intact" "" -- intact
expect 0 "pipeline: ... earlier report intact" "" -- cmp before/report/summary.csv ref/report/summary.csv
expect 0 "pipeline: ... no temporary left" "" -- no_temporaries ref

expect 3 "pipeline: a stage's tool hits the full disk: exit 3, the stage and the file named" \
  "crush_D050_axial: FAILED (exit 3)|crush_D050_axial/effective_case.toml|No space left on device" -- \
  full_disk "$scratch/ref/crush_D050_axial/effective_case" 0 "$gb" run "$tiny" "${changed[@]}" --out ref --no-echo
expect 0 "pipeline: ... the compaction it started from is intact" "" -- \
  cmp before/compact_D050/summary.json ref/compact_D050/summary.json
expect 0 "pipeline: ... no temporary left" "" -- no_temporaries ref
expect 0 "pipeline: ... the failed stage is recorded as failed" '"status": "failed"' -- cat ref/crush_D050_axial/stage.json

rm -rf ref && cp -r before ref
expect 3 "pipeline: the report cannot be written: exit 3, names the file" "report|No space left on device" -- \
  full_disk "$scratch/ref/report/" 0 "$gb" run "$tiny" "${changed[@]}" --out ref --no-echo
expect 0 "pipeline: ... the earlier report is intact" "" -- \
  bash -c "cmp before/report/summary.csv ref/report/summary.csv && cmp before/report/index.html ref/report/index.html"
expect 0 "pipeline: a rerun with room finishes" "report/index.html" -- "$gb" run "$tiny" "${changed[@]}" --out ref --no-echo
finish
