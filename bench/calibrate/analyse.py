#!/usr/bin/env python3
"""Reads one `greenbody-calibrate all` run of bench/calibrate/run.sh and prints
its phases: FE runs, wall seconds (from the stamped log), FE CPU seconds (each
run's own, from OUT/fe_runs/<key>/fem.time written by timed_fem.sh, else from
the "s CPU" of calibrate's progress line), and the idle 2-core estimate.

    bench/calibrate/analyse.py [--csv] [--runs] SCRATCH/LEVEL [JOBS]

Phases, from the lines calibrate prints: material = "all: step 1/2" to
"all: step 2/2"; bond = "all: step 2/2" (the closed-form start's loading run,
then the inverse FE) to "law: material E"; law grid
+ fracture = from "law: material E" (its FE batch: the pair runs and, last, the
fracture plate run) to the end (law fit, file).

Idle estimate. Calibrate's own arithmetic (total CPU - FE CPU) is serial; the
FE runs of one batch go `jobs` at a time, started in calibrate's order as a
process frees (common/subprocess). On an idle machine a run's wall ~ its CPU
(each greenbody-fem is single-threaded: deal.II MPI_InitFinalize(argc, argv, 1)
in fem/main.cpp), so a batch takes the list-scheduling makespan of its runs'
CPU times in that order, which is >= max(sum/jobs, longest run). The estimate
is the sum over batches plus calibrate's own CPU; it is >= max(total CPU/jobs,
critical path). Longest-first order (LPT; Graham, SIAM J. Appl. Math. 17 (1969)
416: within 4/3 of the optimal makespan) is shown beside it.
"""
import heapq
import re
import sys
from pathlib import Path


def case_of(run_dir):
    """(kind, h_max/R, bonded) from a run's effective_case.toml."""
    kind, x, bond = "?", 0.0, 0.0
    table = ""
    try:
        text = (run_dir / "effective_case.toml").read_text()
    except OSError:
        return kind, x, bond
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if line.startswith("["):
            table = line.strip("[]")
            continue
        if "=" not in line:
            continue
        key, value = (s.strip() for s in line.split("=", 1))
        try:
            if table == "contact" and key == "kind":
                kind = value.strip('"')
            elif table == "loading" and key == "h_max_over_R":
                x = float(value)
            elif table == "bond" and key == "strength_Pa":
                bond = float(value)
        except ValueError:
            pass
    return kind, x, bond


def cpu_of(run_dir, logged):
    try:
        user, system = (run_dir / "fem.time").read_text().split("\n")[-2].split()[:2]
        return float(user) + float(system)
    except (OSError, ValueError, IndexError):
        return logged


def makespan(durations, jobs):
    free = [0.0] * jobs
    for d in durations:
        heapq.heappush(free, heapq.heappop(free) + d)
    return max(free)


def time_file(path):
    try:
        wall, user, system = path.read_text().split("\n")[-2].split()[:3]
        return float(wall), float(user) + float(system)
    except (OSError, ValueError, IndexError):
        return float("nan"), float("nan")


PHASES = ("material", "bond", "grid")


def analyse(level_dir, jobs):
    cache = level_dir / "all" / "fe_runs"
    dirs = {p.name[:12]: p for p in cache.iterdir()} if cache.is_dir() else {}
    phase, batches, marks, last_t = None, [], {}, 0.0
    for line in (level_dir / "all.log").read_text().splitlines():
        t, _, body = line.partition(" ")
        try:
            last_t = float(t)
        except ValueError:
            continue
        # "all: step 2/2" opens the bond phase: the closed-form start's FE
        # loading run (bond.strength_Pa = 0) comes before "law: bond: inverse FE".
        for prefix, names in (("all: step 1/2", ("material",)), ("all: step 2/2", ("law", "bond")),
                              ("law: material E", ("grid",))):
            if body.startswith(prefix):
                for name in names:
                    if name not in marks:
                        marks[name] = last_t
                        if name in PHASES:
                            phase = name
        m = re.match(r"fe: (\d+) runs, (\d+) cached, (\d+) to run", body)
        if m:
            batches.append({"phase": phase, "requested": int(m.group(1)), "cached": int(m.group(2)), "runs": []})
            continue
        m = re.match(r"fe: run \d+/\d+ (?:finished|FAILED) (\w+) \(([\d.]+) s(?:, ([\d.]+) s CPU)?\)", body)
        if m and batches:
            d = dirs.get(m.group(1), Path("/nonexistent"))
            kind, x, bond = case_of(d)
            batches[-1]["runs"].append({"kind": kind, "x": x, "bonded": bond > 0,
                                        "cpu": cpu_of(d, float(m.group(3) or "nan"))})
    wall, cpu = time_file(level_dir / "all.time")
    b_wall, b_cpu = time_file(level_dir / "baseline.time")
    end = wall if wall == wall else last_t
    ends = {"material": marks.get("law", end), "bond": marks.get("grid", end), "grid": end}
    out = {"wall": wall, "cpu": cpu, "baseline_wall": b_wall, "baseline_cpu": b_cpu, "finished": "grid" in marks}
    fe_cpu = 0.0
    schedule = {p: 0.0 for p in PHASES}
    lpt = {p: 0.0 for p in PHASES}
    longest = {p: 0.0 for p in PHASES}
    for b in batches:
        runs = b["runs"]
        if not runs or b["phase"] not in PHASES:
            continue
        # calibrate's start order: law grid ascending h_max/R, plate run last;
        # bond fit per trial point ascending h_max/R (the pull-off tests' order)
        order = sorted(runs, key=lambda r: (r["kind"] == "plate", r["x"])) if b["phase"] != "material" else runs
        c = [r["cpu"] for r in order]
        schedule[b["phase"]] += makespan(c, jobs)
        lpt[b["phase"]] += makespan(sorted(c, reverse=True), jobs)
        longest[b["phase"]] += max(c)
        fe_cpu += sum(c)
    for p in PHASES:
        pb = [b for b in batches if b["phase"] == p]
        runs = [r for b in pb for r in b["runs"]]
        out[p] = {
            "batches": len(pb), "started": sum(len(b["runs"]) for b in pb), "cached": sum(b["cached"] for b in pb),
            "wall": (ends[p] - marks[p]) if p in marks else float("nan"),
            "fe_cpu": sum(r["cpu"] for r in runs), "schedule": schedule[p], "lpt": lpt[p], "longest": longest[p],
            "plate": sum(r["kind"] == "plate" for r in runs), "bonded": sum(r["bonded"] for r in runs),
        }
    out["fe_cpu"] = fe_cpu
    out["self_cpu"] = max(cpu - fe_cpu, 0.0) if cpu == cpu else float("nan")
    out["critical_path"] = sum(longest.values()) + out["self_cpu"]
    out["estimate"] = sum(schedule.values()) + out["self_cpu"]
    out["estimate_lpt"] = sum(lpt.values()) + out["self_cpu"]
    out["batches"] = batches
    return out


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    level_dir = Path(args[0])
    jobs = int(args[1]) if len(args) > 1 else 2
    r = analyse(level_dir, jobs)
    level = level_dir.name
    if "--csv" in sys.argv:
        row = [level, r["baseline_wall"], r["baseline_cpu"], r["wall"], r["cpu"], r["cpu"] / r["baseline_cpu"]]
        for p in PHASES:
            row += [r[p]["started"], r[p]["wall"], r[p]["fe_cpu"]]
        row += [r["self_cpu"], r["cpu"] / jobs, r["critical_path"], r["estimate"], r["estimate_lpt"]]
        print(",".join(f"{v:.1f}" if isinstance(v, float) else str(v) for v in row))
        return
    print(f"{level}: calibrate all {r['wall']:.0f} s wall, {r['cpu']:.1f} s CPU "
          f"({r['cpu'] / r['baseline_cpu']:.0f} plate-run equivalents of {r['baseline_cpu']:.2f} s CPU)"
          f"{'' if r['finished'] else ' [law grid not reached]'}")
    names = {"material": "material fit", "bond": "bond fit (inverse FE)", "grid": "law grid + fracture"}
    for p in PHASES:
        q = r[p]
        print(f"  {names[p]:22s} {q['started']:3d} FE runs ({q['cached']} cache hits, {q['batches']} batches, "
              f"{q['bonded']} bonded, {q['plate']} plate): {q['wall']:.0f} s wall, {q['fe_cpu']:.1f} s FE CPU; "
              f"idle {jobs}-process wall {q['schedule']:.0f} s (longest first {q['lpt']:.0f} s)")
    print(f"  calibrate itself {r['self_cpu']:.1f} s CPU; idle {jobs}-core estimate: CPU/{jobs} = "
          f"{r['cpu'] / jobs:.0f} s, critical path {r['critical_path']:.0f} s, batch schedule "
          f"{r['estimate']:.0f} s = {r['estimate'] / 60:.1f} min (longest first {r['estimate_lpt']:.0f} s)")
    if "--runs" in sys.argv:
        for b in r["batches"]:
            if b["runs"]:
                print(f"    {b['phase']}: " + ", ".join(
                    f"{x['kind'][:5]} {x['x']:.3g}{' b' if x['bonded'] else ''} {x['cpu']:.1f}" for x in b["runs"]))


if __name__ == "__main__":
    main()
