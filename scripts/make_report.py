#!/usr/bin/python3
"""The report of a `greenbody run` output folder (issue 7).

    /usr/bin/python3 scripts/make_report.py DIR

Reads DIR/pipeline.json (the stage list the pipeline writes) and each stage's
outputs, and writes DIR/report/: index.html (read this first), report.md, the
PNG figures and summary.csv (the numbers of every stage, no wall times: a
killed-and-resumed run must give the same file as an uninterrupted one).

Sections: plate tests vs fitted FE curves (calibrate/material/fit_curves.csv),
the fitted law vs the FE pair runs (calibrate/law/law_fit_curves.csv),
compaction curves (upper punch pressure vs D), crush curves, strength vs
relative density for both directions with fracture counts, identified
parameters with standard errors and fit residuals, run times, versions and
hashes. A stage that did not run, or an output that is missing, becomes a
"stage not run" entry, never an error: the report is also the place to see
what is missing. Needs matplotlib (Debian python3-matplotlib: use /usr/bin/python3).
"""
import csv
import html
import json
import math
import os
import sys

from plotting import plt, save_figure, write_text  # scripts/plotting.py: headless matplotlib, atomic files


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_csv(path):
    """Rows as dicts (numbers converted), skipping '#' comment lines; None if absent or unreadable."""
    try:
        with open(path, newline="") as f:
            lines = [line for line in f if not line.startswith("#")]
    except OSError:
        return None
    rows = []
    for row in csv.DictReader(lines):
        out = {}
        for k, v in row.items():
            try:
                out[k] = float(v)
            except (TypeError, ValueError):
                out[k] = v
        rows.append(out)
    return rows


def fmt(x, digits=4):
    if x is None:
        return "—"
    if isinstance(x, float):
        if not math.isfinite(x):
            return "—"
        return "%.*g" % (digits, x)
    return str(x)


class Report:
    def __init__(self, out_dir):
        self.out_dir = out_dir
        self.dir = os.path.join(out_dir, "report")
        os.makedirs(self.dir, exist_ok=True)
        self.md = []
        self.html = []
        self.summary = []  # (key, value) for summary.csv

    def heading(self, text):
        self.md.append("\n## " + text + "\n")
        self.html.append("<h2>%s</h2>" % html.escape(text))

    def para(self, text):
        self.md.append(text + "\n")
        self.html.append("<p>%s</p>" % html.escape(text))

    def missing(self, what):
        self.para("Stage not run: " + what)

    def stage_not_run(self, stage):
        """A stage without results, with its status and the pipeline's note on why."""
        self.missing("%s (status %s%s)" % (stage["stage"], stage["status"],
                                           ": " + stage["note"] if stage.get("note") else ""))

    def table(self, header, rows):
        self.md.append("| " + " | ".join(header) + " |")
        self.md.append("|" + "---|" * len(header))
        for r in rows:
            self.md.append("| " + " | ".join(fmt(x) for x in r) + " |")
        self.md.append("")
        h = "<table><tr>" + "".join("<th>%s</th>" % html.escape(c) for c in header) + "</tr>"
        for r in rows:
            h += "<tr>" + "".join("<td>%s</td>" % html.escape(fmt(x)) for x in r) + "</tr>"
        self.html.append(h + "</table>")

    def figure(self, fig, name, caption):
        fig.tight_layout()
        try:
            save_figure(fig, os.path.join(self.dir, name))
        finally:
            plt.close(fig)
        self.md.append("![%s](%s)\n" % (caption, name))
        self.html.append('<figure><img src="%s" alt="%s"><figcaption>%s</figcaption></figure>'
                         % (name, html.escape(caption), html.escape(caption)))

    def write(self, title):
        def atomic(name, text):
            write_text(os.path.join(self.dir, name), text)

        atomic("report.md", "# " + title + "\n" + "\n".join(self.md) + "\n")
        style = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;}table{border-collapse:collapse}"
                 "td,th{border:1px solid #aaa;padding:2px 6px;text-align:right}img{max-width:100%}")
        atomic("index.html", "<!DOCTYPE html><html><head><meta charset='utf-8'><title>%s</title><style>%s</style>"
               "</head><body><h1>%s</h1>%s</body></html>\n"
               % (html.escape(title), style, html.escape(title), "\n".join(self.html)))
        atomic("summary.csv", "key,value\n" + "".join("%s,%s\n" % (k, repr(v) if isinstance(v, float) else v)
                                                     for k, v in self.summary))


def stage_dir(out_dir, stage):
    return os.path.join(out_dir, stage["stage"])


def figure_data_vs_fit(r, curves, group, columns, label, ylabel, title, name, caption, zero_line=False):
    """Force vs approach, one colour per `group` value: the data (dots) and the fitted model (line).
    columns = (approach_m, force_N, model force_N) column names; plotted in µm and mN."""
    h, force, model = columns
    fig, ax = plt.subplots(figsize=(6, 4))
    for key in sorted({row[group] for row in curves}, key=str):
        rows = [row for row in curves if row[group] == key]
        x = [row[h] * 1e6 for row in rows]
        line, = ax.plot(x, [row[force] * 1e3 for row in rows], ".", ms=3, label=label(key, rows))
        ax.plot(x, [row[model] * 1e3 for row in rows], "-", color=line.get_color())
    if zero_line:
        ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("approach h [µm]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7)
    r.figure(fig, name, caption)


def section_calibration(r, out_dir, stages):
    cal = [s for s in stages if s["kind"] == "calibrate"]
    r.heading("Calibration: plate tests and contact law")
    if not cal:
        r.para("law.source = \"preset\": no calibration; the DEM used the analytic law of [dem.law].")
        return
    s = cal[0]
    if s["status"] != "finished":
        r.stage_not_run(s)
    base = stage_dir(out_dir, s)
    curves = read_csv(os.path.join(base, "material", "fit_curves.csv"))
    if curves:
        figure_data_vs_fit(r, curves, "test_id", ("approach_m", "force_N", "model_force_N"),
                           lambda tid, rows: "test %s" % tid, "force F [mN]", "plate tests (dots) vs fitted FE (lines)",
                           "plate_fit.png", "Plate tests: measured (dots) and FE with the fitted material (lines)")
    else:
        r.missing("material fit (calibrate/material/fit_curves.csv absent)")
    fit = read_json(os.path.join(base, "material", "fit_report.json"))
    if fit and isinstance(fit.get("parameters"), dict):
        rows = []
        for name, p in fit["parameters"].items():
            rows.append([name, p.get("value"), p.get("standard_error"), p.get("unit", "")])
            r.summary.append(("material." + name, p.get("value")))
        r.table(["parameter", "value", "standard error", "unit"], rows)
        res = fit.get("residuals") or {}
        if res:
            r.table(["plate test", "RMS/F_max", "RMS/noise"],
                    [[k, v.get("rms_over_F_max"), v.get("rms_over_noise")] for k, v in res.items()])
    summary = read_json(os.path.join(base, "law_summary.json"))  # written by greenbody run from contact_law.h5
    if summary:
        r.para("Contact law %s (family %s, sha256 %s)." % (summary.get("file"), summary.get("law_family"),
                                                          summary.get("file_sha256", "")[:16]))
        params = summary.get("parameters") or {}
        if params:
            r.table(["law parameter", "value", "standard error", "unit"],
                    [[k, v.get("value"), v.get("standard_error"), v.get("unit", "")] for k, v in params.items()])
            for k, v in params.items():
                r.summary.append(("law." + k, v.get("value")))
        rms = summary.get("fit_rms") or {}
        tol = summary.get("fit_tolerance") or {}
        branches = list(tol) or sorted({b for row in rms.values() for b in row})
        if rms:
            r.table(["FE run"] + ["RMS %s (tol %s)" % (b, fmt(tol.get(b))) for b in branches],
                    [[run] + [row.get(b) for b in branches] for run, row in rms.items()])
        frac = summary.get("fracture") or {}
        if frac.get("criterion"):
            r.para("Fracture threshold: %s, Weibull modulus %s, scale %s %s, reference diameter %s m."
                   % (frac["criterion"], fmt(frac.get("weibull_modulus")), fmt(frac.get("scale")),
                      frac.get("scale_units", ""), fmt(frac.get("reference_diameter_m"))))
            if frac.get("modulus_identifiable") is False:
                r.para("WARNING: the fracture tests do not determine the Weibull modulus (SE/m > 0.3); the DEM "
                       "uses the scale but not the modulus (every granule at the scale) unless the crush case "
                       "sets fracture.weibull_modulus_from.")
    else:
        r.missing("law parameters (calibrate/law_summary.json absent: no contact_law.h5)")
    law = read_csv(os.path.join(base, "law", "law_fit_curves.csv"))
    if law:
        figure_data_vs_fit(r, law, "run", ("h_m", "F_N", "law_F_N"),
                           lambda run, rows: "h_max/R = %s" % fmt(rows[0].get("h_max_over_R"), 3),
                           "force F [mN] (< 0: bonded tension)",
                           "FE pair runs (dots) vs fitted law (lines): load, unload, tension", "law_fit.png",
                           "Contact law: FE granule-pair runs (dots) and the fitted law (lines)", zero_line=True)
    else:
        r.missing("contact-law fit (calibrate/law/law_fit_curves.csv absent)")


def section_compaction(r, out_dir, stages):
    r.heading("Die compaction")
    compacts = [s for s in stages if s["kind"] == "compact"]
    rows, curves = [], []
    for s in compacts:
        summ = read_json(os.path.join(stage_dir(out_dir, s), "summary.json")) if s["status"] == "finished" else None
        if not summ:
            r.stage_not_run(s)
            continue
        rows.append([s["stage"], s.get("relative_density"), summ.get("compact_relative_density"),
                     summ.get("max_punch_pressure_Pa", float("nan")) / 1e6, summ.get("spring_back_axial"),
                     summ.get("spring_back_radial"), summ.get("eject_relative_density"), summ.get("particles")])
        for key in ("compact_relative_density", "max_punch_pressure_Pa", "spring_back_axial", "spring_back_radial",
                    "eject_relative_density", "eject_intact_bonds"):
            r.summary.append(("%s.%s" % (s["stage"], key), summ.get(key)))
        c = read_csv(os.path.join(stage_dir(out_dir, s), "compaction.csv"))
        if c:
            curves.append((s, summ, c))
    if rows:
        r.table(["stage", "target D", "D reached", "max punch pressure [MPa]", "axial spring-back",
                 "radial spring-back", "D after ejection", "granules"], rows)
    if curves:
        fig, ax = plt.subplots(figsize=(6, 4))
        for s, summ, c in curves:
            down = [row for row in c if row.get("stage") == "compact"]
            die_r = None
            # pressure = upper punch force / die cross-section; the die radius is in the effective case.
            case = os.path.join(stage_dir(out_dir, s), "effective_case.toml")
            try:
                import tomllib  # Python >= 3.11
                with open(case, "rb") as f:
                    die_r = tomllib.load(f)["die"]["radius_m"]
            except Exception:  # noqa: BLE001 - older Python or no case: plot the force instead
                die_r = None
            area = math.pi * die_r ** 2 if die_r else None
            ax.plot([row["relative_density"] for row in down],
                    [row["upper_punch_force_N"] / area / 1e6 if area else row["upper_punch_force_N"] for row in down],
                    label=s["stage"])
        ax.set_xlabel("relative density D")
        ax.set_ylabel("upper punch pressure [MPa]")
        ax.set_title("compaction curves")
        ax.legend(fontsize=7)
        r.figure(fig, "compaction.png", "Die compaction: upper punch pressure vs relative density")


def section_crush(r, out_dir, stages):
    r.heading("Crushing: axial and diametral")
    crushes = [s for s in stages if s["kind"] == "crush"]
    if not crushes:
        r.missing("no crush stages in the pipeline")
        return
    # Which granule fracture threshold the crushes used (greenbody run decides it).
    for threshold in sorted({s["fracture_threshold"] for s in crushes if s.get("fracture_threshold")}):
        r.para("Granule fracture threshold of the crushes: %s." % threshold)
    fig, ax = plt.subplots(figsize=(6, 4))
    any_curve = False
    rows = []
    strength = {}  # direction -> [(D, strength, fractured)]
    for s in crushes:
        d = s.get("direction", "")
        summ = read_json(os.path.join(stage_dir(out_dir, s), "summary.json")) if s["status"] == "finished" else None
        if not summ:
            r.stage_not_run(s)
            continue
        key = "axial_strength_Pa" if d == "axial" else "diametral_strength_Pa"
        sigma = summ.get(key)
        comp = read_json(os.path.join(out_dir, s.get("depends_on", ""), "summary.json")) or {}
        D = comp.get("eject_relative_density", s.get("relative_density"))
        rows.append([s["stage"], d, D, summ.get("peak_force_N"), sigma, summ.get("fractured_granules"),
                     summ.get("broken_bonds")])
        for k in ("peak_force_N", key, "fractured_granules", "broken_bonds"):
            r.summary.append(("%s.%s" % (s["stage"], k), summ.get(k)))
        if sigma is not None:
            strength.setdefault(d, []).append((D, sigma, summ.get("fractured_granules")))
        c = read_csv(os.path.join(stage_dir(out_dir, s), "crush_%s.csv" % d))
        if c:
            ax.plot([row["platen_displacement_m"] * 1e6 for row in c], [row["force_N"] * 1e3 for row in c],
                    "-" if d == "axial" else "--", label=s["stage"])
            any_curve = True
    if rows:
        r.table(["stage", "direction", "D of the compact", "peak force [N]", "strength [Pa]", "fractured granules",
                 "broken bonds"], rows)
    if any_curve:
        ax.set_xlabel("platen displacement [µm]")
        ax.set_ylabel("force [mN]")
        ax.set_title("crush curves (axial solid, diametral dashed)")
        ax.legend(fontsize=7)
        r.figure(fig, "crush.png", "Crush curves: platen force vs displacement")
    else:
        plt.close(fig)
    if strength:
        section_sanity(r, out_dir, stages, strength)
        fig, ax = plt.subplots(figsize=(6, 4))
        for d, pts in sorted(strength.items()):
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] / 1e6 for p in pts], "o-", label=d)
            for D, sig, nf in pts:
                ax.annotate("%s fract." % fmt(nf), (D, sig / 1e6), fontsize=7, textcoords="offset points",
                            xytext=(4, 4))
        ax.set_xlabel("relative density D (after ejection)")
        ax.set_ylabel("strength [MPa]")
        ax.set_title("strength vs relative density: axial 4F/(πD²), diametral 2F/(πDH)")
        ax.legend()
        r.figure(fig, "strength.png", "Strength vs relative density, both directions (labels: fractured granules)")


def section_sanity(r, out_dir, stages, strength):
    """The physical expectations of issue 7: strength rises with relative density, the axial strength is above
    the diametral one at the same density, spring-back is a few percent. Stated, not enforced."""
    rows = []
    for d, pts in sorted(strength.items()):
        pts = sorted(pts)
        if len(pts) >= 2:
            rising = all(b[1] > a[1] for a, b in zip(pts, pts[1:]))
            rows.append(["%s strength rises with D" % d, "yes" if rising else "NO"])
    ax = {round(p[0], 6): p[1] for p in strength.get("axial", [])}
    di = {round(p[0], 6): p[1] for p in strength.get("diametral", [])}
    common = sorted(set(ax) & set(di))
    if common:
        above = all(ax[D] > di[D] for D in common)
        rows.append(["axial strength above diametral (%d densities)" % len(common), "yes" if above else "NO"])
    for s in stages:
        if s["kind"] == "compact" and s["status"] == "finished":
            summ = read_json(os.path.join(stage_dir(out_dir, s), "summary.json")) or {}
            sb = summ.get("spring_back_axial")
            if sb is not None:
                rows.append(["%s axial spring-back %s %%: a few percent (0.5-10 %%)" % (s["stage"], fmt(100 * sb, 3)),
                             "yes" if 0.005 <= sb <= 0.10 else "NO"])
    if rows:
        r.table(["expectation", "met"], rows)


def section_provenance(r, out_dir, manifest, stages):
    r.heading("Run times, versions and hashes")
    rows = [[s["stage"], s["status"] + (" (reused)" if s.get("skipped") else ""), s.get("wall_time_s"),
             s.get("cpu_time_s"), s.get("tool_version", ""), (s.get("input_sha256") or "")[:16]] for s in stages]
    r.table(["stage", "status", "wall time [s]", "CPU time [s]", "tool", "input sha256 (first 16)"], rows)
    r.table(["item", "value"], [[k, manifest.get(k, "")] for k in
                                ("tool", "command", "pipeline_file", "pipeline_case_sha256", "dem_version",
                                 "dem_sha256", "calibrate_version", "calibrate_sha256", "total_wall_time_s", "date")])


def main(argv):
    if len(argv) != 2:
        print("usage: make_report.py DIR (the --out folder of greenbody run)", file=sys.stderr)
        return 2
    out_dir = argv[1]
    manifest = read_json(os.path.join(out_dir, "pipeline.json"))
    if manifest is None:
        print("make_report.py: error: %s: no readable pipeline.json (run `greenbody run` first)" % out_dir,
              file=sys.stderr)
        return 2
    stages = manifest.get("stages", [])
    try:
        r = Report(out_dir)
    except OSError as e:
        print("make_report.py: error: cannot write %s/report: %s" % (out_dir, e), file=sys.stderr)
        return 3
    name = manifest.get("name", "")
    r.para("Pipeline %s, law source: %s%s. Stages: %d; finished: %d."
           % (manifest.get("pipeline_file", ""), manifest.get("law_source", ""),
              " (quick variant)" if manifest.get("quick") else "", len(stages),
              sum(1 for s in stages if s["status"] == "finished")))
    for section in (section_calibration, section_compaction, section_crush):
        try:
            section(r, out_dir, stages)
        except OSError as e:  # a figure that cannot be written: the disk, not the data
            print("make_report.py: error: cannot write %s: %s" % (e.filename or r.dir, e.strerror or e),
                  file=sys.stderr)
            return 3
        except Exception as e:  # noqa: BLE001 - one broken output must not hide the rest of the report
            r.para("Section failed to render: %s: %s" % (type(e).__name__, e))
    section_provenance(r, out_dir, manifest, stages)
    try:
        r.write("greenbody report: " + name)
    except OSError as e:
        print("make_report.py: error: cannot write %s: %s" % (e.filename or r.dir, e.strerror or e),
              file=sys.stderr)
        return 3
    print("summary (%s):" % os.path.join(r.dir, "summary.csv"))
    for k, v in r.summary:
        print("  %-48s %s" % (k, fmt(v, 6)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
