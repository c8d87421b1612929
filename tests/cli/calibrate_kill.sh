#!/usr/bin/env bash
# usage: calibrate_kill.sh GREENBODY_CALIBRATE SCRATCH_DIR SOURCE_DIR
# SIGTERM to greenbody-calibrate while its FE children run: the signal reaches
# every child, none survives, the unfinished runs leave no cache entry and no
# output is written; the rerun reuses the finished runs and gives the result of
# an uninterrupted calibration. Then SIGKILL: the children die with it
# (PR_SET_PDEATHSIG). The FE solver is a stand-in (tests/calibrate/fake_fem.py
# behind a wrapper that records its pid and, from the 5th run on, waits), so
# this takes seconds.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup calibrate scratch src -- "$@"
mkdir pids

cat > slow_fem.py <<PY
#!/usr/bin/python3
import os, sys, time
pids = "$scratch/pids"
open(os.path.join(pids, str(os.getpid())), "w").close()
if len(os.listdir(pids)) > int(os.environ.get("FAST_RUNS", "1000000")):
    time.sleep(60)
fake = "$src/tests/calibrate/fake_fem.py"
os.execv(fake, [fake] + sys.argv[1:])
PY
chmod +x slow_fem.py
args=(material --tests "$src/examples/powder_A/granule_tests/plate_tests.csv" --set fem.executable="$scratch/slow_fem.py"
      --set fem.jobs=2 --set fit.max_iterations=3)

# wait_for_pids N: until N stand-in runs have started (10 s at most)
wait_for_pids() {
  for _ in $(seq 100); do
    [ "$(ls pids | wc -l)" -ge "$1" ] && return 0
    sleep 0.1
  done
  return 1
}
# alive: the recorded stand-in runs that still exist (a zombie waiting for
# its new parent to reap it does not count)
alive() {
  local p s
  for p in $(ls pids); do
    s=$(ps -o stat= -p "$p" 2>/dev/null) && [[ $s != Z* ]] && echo "$p"
  done
}
# none_alive_within N: no recorded run left after at most N tenths of a second
none_alive_within() {
  for _ in $(seq "$1"); do
    [ -z "$(alive)" ] && return 0
    sleep 0.1
  done
  return 1
}

expect 0 "reference: an uninterrupted calibration" "material: E =" -- "$calibrate" "${args[@]}" --out reference
rm -f pids/*

# 1. SIGTERM while runs 5 and 6 (of the 10-run start grid) are running; 1-4 have finished.
FAST_RUNS=4 "$calibrate" "${args[@]}" --out killed > killed.log 2>&1 &
cal=$!
wait_for_pids 6 && sleep 0.5
expect 0 "two FE runs are running when SIGTERM comes" "" -- bash -c "[ $(alive | wc -l) -eq 2 ]"
kill -TERM "$cal"
rc=0
wait "$cal" || rc=$?
expect 0 "calibrate exits 143 (SIGTERM) with a message" "" -- bash -c "[ $rc -eq 143 ] && grep -q 'interrupted by SIGTERM' killed.log"
expect 0 "no FE child survives" "" -- bash -c "[ -z \"$(alive)\" ]"
expect 0 "the 4 finished runs stay cached, the 2 stopped ones leave nothing" "" -- bash -c \
  "[ \$(ls killed/fe_runs | wc -l) -eq 4 ] && [ \$(ls killed/fe_runs/*/curve.csv | wc -l) -eq 4 ]"
expect 0 "no result and no temporary file in --out" "" -- bash -c \
  "[ ! -e killed/material.toml ] && [ ! -e killed/fit_report.json ] && [ ! -e killed/fit_curves.csv ] && \
   [ -z \"\$(find killed -name '*.tmp*')\" ]"

# 2. the rerun resumes: the finished runs are reused, the result is the uninterrupted one
# (the log's tail on failure: the error is at its end)
expect 0 "the rerun completes" "material: E =" -- bash -c \
  "'$calibrate' ${args[*]@Q} --out killed > rerun.log 2>&1; rc=\$?; tail -4 rerun.log; exit \$rc"
expect 0 "the rerun reuses the 4 cached runs" "" -- bash -c \
  "grep -q '\"fe_cache_hits\": *[4-9]' killed/fit_report.json || grep -q '\"fe_cache_hits\": *[1-9][0-9]' killed/fit_report.json"
expect 0 "the rerun's material equals the uninterrupted run's" "" -- bash -c \
  "[ -s killed/material.toml ] && diff <(grep -v '^#' reference/material.toml) <(grep -v '^#' killed/material.toml)"

# 3. SIGKILL (no handler runs): the children die with calibrate
rm -f pids/*
FAST_RUNS=0 "$calibrate" "${args[@]}" --out killed9 > killed9.log 2>&1 &
cal=$!
wait_for_pids 2 && sleep 0.3
kill -KILL "$cal"
wait "$cal" 2>/dev/null
# Without PR_SET_PDEATHSIG the stand-ins would sleep on for a minute.
none_alive_within 50 && gone=yes || gone=no
expect 0 "after SIGKILL no FE child survives (within 5 s)" "" -- bash -c "[ $(ls pids | wc -l) -eq 2 ] && [ $gone = yes ]"
finish
