#!/bin/bash
# greenbody's own performance ratios on die-fill-compact, all in one
# invocation (the machine is shared: absolute rates drift, ratios of runs
# made in turn hold better; REPEAT alternates the runs and prints medians and
# the min-max spread of each ratio).
#
#   bench/dem_compact/ratios.sh [N] [STEPS]      (defaults 5000 20000)
#
#   threads     2 OpenMP threads vs 1 (goal >= 1.7x the particle-steps/s),
#               in the environment as it is (no OMP_WAIT_POLICY: the team
#               waits at the engine's own barriers, team_barrier.h) and with
#               OMP_WAIT_POLICY=passive (libgomp's forks and the list builds'
#               loops then sleep at once), the per-phase shares of the loop,
#               the load average, and two 1-thread copies at once vs one
#               alone (what the two vCPUs can give this workload with no
#               sharing at all)
#   shared      the shared-core case: 2 threads vs 1 while `yes` runs on core
#               0 (taskset), SHARED_STEPS steps (default 2000); 2 threads
#               must not collapse (libgomp's default spinning: 19x slower)
#   law         the tabulated family (a contact_law.h5 sampled by
#               `greenbody-dem law-table` from the elastic-plastic adhesive
#               preset of examples/law_test, E and nu of the benchmark) vs
#               hertz_mindlin, 1 thread (goal: cost <= 1.5x)
#   scaling     time per particle-step at each N of SCALING (default
#               "5000 50000 500000"), SCALE_STEPS steps each (default 2000:
#               the same phi 0.33 -> 0.62 at every N, the box height is the
#               same), relative to the first N (goal within 20 %)
#   memory      engine bytes per particle (explicit accounting of every
#               array it holds, Engine::memory_bytes) and peak RSS / N
#
# Environment: as run.sh (common.sh), plus REPEAT (default 3), SCALING,
# SCALE_STEPS, SHARED_STEPS, PARTS (default "threads law scaling"), TILE (default 1: see
# common.sh; TILE=0 draws every N with gen_packing.py).
set -euo pipefail
N=${1:-5000}
STEPS=${2:-20000}
source "$(dirname "$0")/common.sh"
REPEAT=${REPEAT:-3}
SCALING=${SCALING:-"5000 50000 500000"}
SCALE_STEPS=${SCALE_STEPS:-2000}
PARTS=${PARTS:-"threads law scaling"}
export TILE=${TILE:-1}  # N = 5000 k^2 from k x k tiles of the 5000 packing (common.sh)

# The tabulated law file (the same sampling the demo uses).
LAW=$SCRATCH/law/contact_law.h5
if [[ " $PARTS " == *" law "* ]] && [ ! -f "$LAW" ]; then
  "$GREENBODY_DEM" law-table "$ROOT/examples/law_test/elastic_plastic_adhesive.toml" --out "$SCRATCH/law" > /dev/null
fi

packing "$N" "$STEPS"
for rep in $(seq 1 "$REPEAT"); do
  [ "${SUMMARY_ONLY:-0}" = 1 ] && break  # only print the summary of the runs in SCRATCH
  for part in $PARTS; do
    case $part in
      threads)
        greenbody "$SCRATCH/threads1_rep$rep" 1 "$STEPS"
        greenbody "$SCRATCH/threads2_rep$rep" 2 "$STEPS"
        # libgomp passive: its fork/join (once per list rebuild) and the list
        # builds' loops sleep at once; the steps' barriers are the engine's.
        OMP_WAIT_POLICY=passive greenbody "$SCRATCH/threads2passive_rep$rep" 2 "$STEPS"
        # The ceiling: two independent 1-thread runs at once (no sharing, no
        # barriers). On two real cores each runs as fast as one alone; on two
        # hyperthreads of one core (a VM's vCPUs may be) both slow down.
        greenbody "$SCRATCH/copyA_rep$rep" 1 "$STEPS" &
        greenbody "$SCRATCH/copyB_rep$rep" 1 "$STEPS"
        wait ;;
      shared)
        # One core kept busy by another process: 1 thread (the scheduler
        # gives it the other core) vs 2 (one of them shares core 0).
        packing "$N" "${SHARED_STEPS:-2000}"
        taskset -c 0 yes > /dev/null &
        hog=$!
        greenbody "$SCRATCH/shared1_rep$rep" 1 "${SHARED_STEPS:-2000}"
        greenbody "$SCRATCH/shared2_rep$rep" 2 "${SHARED_STEPS:-2000}"
        kill "$hog"; wait "$hog" 2> /dev/null || true
        packing "$N" "$STEPS" ;;
      law)
        greenbody "$SCRATCH/hertz_rep$rep" 1 "$STEPS"
        greenbody "$SCRATCH/tabulated_rep$rep" 1 "$STEPS" --set law.family=tabulated --set law.file="$LAW" ;;
      scaling)
        for n in $SCALING; do
          packing "$n" "$SCALE_STEPS"
          greenbody "$SCRATCH/scale${n}_rep$rep" 1 "$SCALE_STEPS"
        done
        packing "$N" "$STEPS" ;;
    esac
  done
done

"$PYTHON" - "$SCRATCH" "$REPEAT" "$PARTS" "$SCALING" <<'PY'
import json, statistics, sys
scratch, repeat, parts, scaling = sys.argv[1], int(sys.argv[2]), sys.argv[3].split(), sys.argv[4].split()
def load(name, k):
    s = json.load(open("%s/%s_rep%d/summary.json" % (scratch, name, k)))
    wall, user, sys_, rss = open("%s/%s_rep%d.time" % (scratch, name, k)).read().split()
    s["cpu_s"] = float(user) + float(sys_)
    s["rss_kB"] = int(rss)
    s["wall_s"] = float(wall)
    try:
        s["load"] = [float(x) for x in open("%s/%s_rep%d.load" % (scratch, name, k)).read().split()]
    except OSError:
        s["load"] = []
    return s
def loads(names):
    l = [x for name in names for k in range(1, repeat + 1) for x in load(name, k)["load"]]
    return "load average (1 min) before/after the runs: min %.2f, median %.2f, max %.2f" % (
        min(l), statistics.median(l), max(l)) if l else "load average not recorded"
def phases(name):
    # Engine::PhaseSeconds (bench-compact's summary.json), shares of the loop, median over the rounds
    keys = ("drift", "rebuild", "forces", "reduction", "walls")
    share = {key: statistics.median(load(name, k)["phase_s"][key] / load(name, k)["loop_s"] for k in range(1, repeat + 1))
             for key in keys}
    return ", ".join("%s %.1f %%" % (key, 100 * share[key]) for key in keys)
def teams(name):
    # summary.json's team_steps_<t>_thread(s) (run.adaptive_team): steps on each team size, summed over the rounds
    total = {}
    for k in range(1, repeat + 1):
        for key, steps in load(name, k).items():
            if key.startswith("team_steps_"):
                size = int(key.split("_")[2])
                total[size] = total.get(size, 0) + steps
    return ", ".join("%d on %d thread(s)" % (total[t], t) for t in sorted(total)) or "not recorded"
def ratio(a, b, key, invert=False):
    r = [load(a, k)[key] / load(b, k)[key] for k in range(1, repeat + 1)]
    r = [1 / x for x in r] if invert else r
    return statistics.median(r), min(r), max(r)
def show(label, m, lo, hi, goal):
    print("%-44s %8.3f   (min %.3f, max %.3f; goal %s)" % (label, m, lo, hi, goal))
print("greenbody die-fill-compact ratios, %d alternating run(s) each, medians; files %s" % (repeat, scratch))
# Rates over the stepping loop's wall time (bench-compact's loop_s), and,
# robust to the other load descheduling a 1-thread run, over the process's
# CPU time (user + sys from /usr/bin/time; includes reading and setup).
print("(wall = the loop's wall time; CPU = the process's user + sys seconds)")
if "threads" in parts:
    one = load("threads1", 1)
    print("N = %d, %d steps: 1 thread %.4e p-steps/s, %d list builds (%.0f per 1000 steps)" % (
        one["particles"], one["steps"], one["particle_steps_per_s"], one["rebuilds"], 1000.0 * one["rebuilds"] / one["steps"]))
    show("2 threads / 1 thread, particle-steps/s (wall)", *ratio("threads2", "threads1", "particle_steps_per_s"), ">= 1.7")
    show("  dense phase (last 10 % of the steps)", *ratio("threads2", "threads1", "dense_particle_steps_per_s"), "")
    show("  CPU seconds, 2 threads / 1 thread", *ratio("threads2", "threads1", "cpu_s"), "~1")
    show("  process wall seconds, 1 thread / 2 threads", *ratio("threads1", "threads2", "wall_s"), "")
    show("2 threads OMP_WAIT_POLICY=passive / 1 (wall)",
         *ratio("threads2passive", "threads1", "particle_steps_per_s"), ">= 1.7")
    show("  CPU seconds, 2 threads passive / 1 thread", *ratio("threads2passive", "threads1", "cpu_s"), "")
    # Two 1-thread copies at once: their combined throughput over one alone
    # (2 x its loop time / the copies' mean loop time), and the CPU seconds a
    # copy needs over one alone (1: two real cores; ~1.7: one core, 2 hyperthreads).
    both = [2 * load("threads1", k)["loop_s"] / statistics.mean([load("copyA", k)["loop_s"], load("copyB", k)["loop_s"]])
            for k in range(1, repeat + 1)]
    show("two 1-thread copies at once / one alone (wall)", statistics.median(both), min(both), max(both),
         "2 = two real cores; the 2-thread ceiling")
    show("  CPU seconds per copy / one alone", *ratio("copyA", "threads1", "cpu_s"), "1 = two real cores")
    print("  steps per team size, 2 threads: %s; passive: %s" % (teams("threads2"), teams("threads2passive")))
    print("  " + loads(["threads1", "threads2", "threads2passive", "copyA"]))
    if "phase_s" in one:
        print("  phases of the loop, 1 thread:  " + phases("threads1"))
        print("  phases of the loop, 2 threads: " + phases("threads2"))
        print("  phases, 2 threads passive:     " + phases("threads2passive"))
if "shared" in parts:
    show("shared core: 2 threads / 1 thread (wall)", *ratio("shared2", "shared1", "particle_steps_per_s"),
         "not << 1 (no collapse)")
    show("  process wall seconds, 1 thread / 2 threads", *ratio("shared1", "shared2", "wall_s"), "")
    show("  CPU seconds, 2 threads / 1 thread", *ratio("shared2", "shared1", "cpu_s"), "")
    print("  steps per team size, 2 threads: " + teams("shared2"))
    print("  " + loads(["shared1", "shared2"]))
if "law" in parts:
    show("tabulated / hertz_mindlin, time per p-step (wall)", *ratio("tabulated", "hertz", "particle_steps_per_s", True),
         "<= 1.5")
    show("  dense phase", *ratio("tabulated", "hertz", "dense_particle_steps_per_s", True), "")
    show("  CPU seconds, tabulated / hertz_mindlin", *ratio("tabulated", "hertz", "cpu_s"), "<= 1.5")
if "scaling" in parts:
    first = scaling[0]
    for n in scaling:
        s = load("scale" + n, 1)
        per = [1e9 / load("scale" + n, k)["particle_steps_per_s"] for k in range(1, repeat + 1)]
        cpu = [1e9 * load("scale" + n, k)["cpu_s"] / (load("scale" + n, k)["particles"] * load("scale" + n, k)["steps"])
               for k in range(1, repeat + 1)]
        cpu_first = [1e9 * load("scale" + first, k)["cpu_s"] /
                     (load("scale" + first, k)["particles"] * load("scale" + first, k)["steps"]) for k in range(1, repeat + 1)]
        m, lo, hi = ratio("scale" + n, "scale" + first, "particle_steps_per_s", True)
        print("N = %7s: %7.1f ns per particle-step wall (x %.3f of N = %s, min %.3f, max %.3f), %6.1f ns CPU (x %.3f); "
              "goal within 20 %%; %4.0f B/particle engine, peak RSS %6.0f B/particle, %d rebuilds"
              % (n, statistics.median(per), m, first, lo, hi, statistics.median(cpu),
                 statistics.median(c / f for c, f in zip(cpu, cpu_first)), s["engine_bytes_per_particle"],
                 1024.0 * s["rss_kB"] / s["particles"], s["rebuilds"]))
PY
