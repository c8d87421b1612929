#!/usr/bin/python3
"""PNG plots of a set of plain greenbody-dem runs (issue 6, point 7).

    /usr/bin/python3 scripts/plot_dem_runs.py RUN_DIR... --out DIR

Each RUN_DIR is the --out of a `greenbody-dem compact` (it holds compaction.csv)
or of a `greenbody-dem crush` (crush_axial.csv or crush_diametral.csv and
summary.json, whose "compact" names the compaction it started from). Writes,
atomically, into DIR:

  compaction.png  upper punch pressure (force / die cross-section, the die
                  radius from the run's effective_case.toml) vs relative
                  density, one line per compaction (the compact stage);
  crush.png       crush force vs platen displacement (axial solid,
                  diametral dashed), one line per crush;
  strength.png    strength vs relative density of the compact after
                  ejection (eject_relative_density of its compaction), axial
                  4F/(pi D^2) and diametral 2F/(pi D H) (summary.json);
  runs.csv        one row per run: folder, kind, direction, relative density,
                  peak force, strength.

A figure with nothing to plot is not written (stated on stdout). A RUN_DIR
that is neither kind, or an unreadable file, is an error naming it: exit 2;
an unwritable DIR: exit 3. Needs matplotlib (/usr/bin/python3, Debian
python3-matplotlib).
"""
import argparse
import math
import os
import sys

from make_report import read_csv, read_json  # scripts/make_report.py: the same readers as the report
from plotting import case_value, plt, save_figure, write_text  # headless matplotlib, atomic files


class RunError(Exception):
    """A run folder that cannot be plotted (exit 2)."""


def load_run(path):
    """The run in `path` as a dict: kind ('compact' | 'crush'), its curve rows and summary."""
    run = {"dir": path, "name": os.path.basename(os.path.normpath(path))}
    if not os.path.isdir(path):
        raise RunError("%s: not a directory" % path)
    compaction = os.path.join(path, "compaction.csv")
    crushes = [d for d in ("axial", "diametral") if os.path.exists(os.path.join(path, "crush_%s.csv" % d))]
    if os.path.exists(compaction):
        run["kind"] = "compact"
        run["curve"] = read_csv(compaction)
        if run["curve"] is None:
            raise RunError("%s: cannot be read" % compaction)
        run["summary"] = read_json(os.path.join(path, "summary.json")) or {}
        run["die_radius_m"] = case_value(os.path.join(path, "effective_case.toml"), "die", "radius_m")
        return run
    if crushes:
        run["kind"] = "crush"
        run["direction"] = crushes[0]
        curve_file = os.path.join(path, "crush_%s.csv" % crushes[0])
        run["curve"] = read_csv(curve_file)
        if run["curve"] is None:
            raise RunError("%s: cannot be read" % curve_file)
        summary_file = os.path.join(path, "summary.json")
        run["summary"] = read_json(summary_file)
        if run["summary"] is None:
            raise RunError("%s: missing or not JSON (an unfinished crush?)" % summary_file)
        return run
    raise RunError("%s: holds neither compaction.csv nor crush_axial.csv / crush_diametral.csv; give the --out "
                   "folder of a greenbody-dem compact or crush" % path)


def compact_density(crush, compactions):
    """Relative density of the compact a crush started from: its compaction's eject_relative_density (from the
    runs given, else from the folder named in the crush's summary.json)."""
    source = crush["summary"].get("compact")
    if not source:
        return None
    for c in compactions:
        if os.path.realpath(c["dir"]) == os.path.realpath(source):
            return c["summary"].get("eject_relative_density")
    summary = read_json(os.path.join(source, "summary.json")) or {}
    return summary.get("eject_relative_density")


def finish_plot(fig, ax, out, xlabel, ylabel, title, legend_fontsize=None):
    """Labels, title and legend of one of the figures, then its PNG (written atomically); closes the figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=legend_fontsize)
    save_figure(fig, out)
    plt.close(fig)


def plot_compaction(compactions, out):
    fig, ax = plt.subplots(figsize=(6, 4))
    for c in compactions:
        rows = [r for r in c["curve"] if r.get("stage") == "compact"]
        area = math.pi * c["die_radius_m"] ** 2 if c["die_radius_m"] else None
        ax.plot([r["relative_density"] for r in rows],
                [r["upper_punch_force_N"] / area / 1e6 if area else r["upper_punch_force_N"] for r in rows],
                label=c["name"])
    finish_plot(fig, ax, out, "relative density D",
                "upper punch pressure [MPa]" if all(c["die_radius_m"] for c in compactions)
                else "upper punch force [N] / pressure [MPa]",
                "die compaction", legend_fontsize=7)


def plot_crush(crushes, out):
    fig, ax = plt.subplots(figsize=(6, 4))
    for c in crushes:
        ax.plot([r["platen_displacement_m"] * 1e6 for r in c["curve"]], [r["force_N"] * 1e3 for r in c["curve"]],
                "-" if c["direction"] == "axial" else "--", label="%s (%s)" % (c["name"], c["direction"]))
    finish_plot(fig, ax, out, "platen displacement [µm]", "force [mN]", "crush curves (axial solid, diametral dashed)",
                legend_fontsize=7)


def plot_strength(points, out):
    fig, ax = plt.subplots(figsize=(6, 4))
    for direction, pts in sorted(points.items()):
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] / 1e6 for p in pts], "o-", label=direction)
    finish_plot(fig, ax, out, "relative density D (after ejection)", "strength [MPa]",
                "strength: axial 4F/(πD²), diametral 2F/(πDH)")


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR")
    ap.add_argument("--out", required=True, metavar="DIR")
    args = ap.parse_args(argv)
    try:
        runs = [load_run(p) for p in args.runs]
    except RunError as e:
        print("plot_dem_runs: error: %s" % e, file=sys.stderr)
        return 2
    compactions = [r for r in runs if r["kind"] == "compact"]
    crushes = [r for r in runs if r["kind"] == "crush"]
    strength, rows = {}, ["run,kind,direction,relative_density,peak_force_N,strength_Pa"]
    for c in compactions:
        rows.append("%s,compact,,%s,," % (c["dir"], c["summary"].get("eject_relative_density",
                                                                       c["summary"].get("compact_relative_density", ""))))
    for c in crushes:
        D = compact_density(c, compactions)
        sigma = c["summary"].get("%s_strength_Pa" % c["direction"])
        if D is not None and sigma is not None:
            strength.setdefault(c["direction"], []).append((D, sigma))
        rows.append("%s,crush,%s,%s,%s,%s" % (c["dir"], c["direction"], "" if D is None else repr(D),
                                              repr(c["summary"].get("peak_force_N", "")), "" if sigma is None
                                              else repr(sigma)))
    try:
        os.makedirs(args.out, exist_ok=True)
        written = []
        for name, items, plot in (("compaction.png", compactions, plot_compaction), ("crush.png", crushes, plot_crush),
                                  ("strength.png", strength, plot_strength)):
            if items:
                plot(items, os.path.join(args.out, name))
                written.append(name)
            else:
                print("plot_dem_runs: %s not written: no run to plot in it" % name)
        write_text(os.path.join(args.out, "runs.csv"), "\n".join(rows) + "\n")
    except OSError as e:
        print("plot_dem_runs: error: %s: %s" % (e.filename or args.out, e.strerror), file=sys.stderr)
        return 3
    print("plot_dem_runs: wrote %s in %s" % (", ".join(written + ["runs.csv"]), args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
