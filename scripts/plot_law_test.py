#!/usr/bin/python3
"""Plot greenbody-dem law-test runs: normal force vs approach coloured by branch,
contact radius, and tangential force vs tangential displacement.

usage: plot_law_test.py RUN_DIR [RUN_DIR ...] --out FIGURE.png
Each RUN_DIR holds the law_test.csv and effective_case.toml of one law-test.
"""
import argparse
import csv
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BRANCH_COLOURS = {"loading": "tab:red", "unloading": "tab:blue", "tension": "tab:green", "separated": "0.6"}


def read_run(run_dir):
    path = os.path.join(run_dir, "law_test.csv")
    family = "?"
    rows = []
    with open(path, newline="") as f:
        lines = [l for l in f if not l.startswith("#") or "law.family" in l]
    for l in lines:
        if l.startswith("#") and "law.family = " in l:
            family = l.split("law.family = ")[1].split(";")[0].strip()
    reader = csv.DictReader(l for l in lines if not l.startswith("#"))
    for r in reader:
        rows.append(r)
    if not rows:
        sys.exit(f"plot_law_test: {path}: no data rows")
    radius = None
    case = os.path.join(run_dir, "effective_case.toml")
    if os.path.exists(case):
        table = None
        for line in open(case):
            line = line.split("#")[0].strip()
            if line.startswith("["):
                table = line.strip("[]")
            elif table == "pair" and line.startswith("radius_m"):
                radius = float(line.split("=")[1])
    return family, rows, radius or 1.0


def segments(rows, key_x, key_y, scale_x, scale_y):
    """Consecutive runs of one branch, so each is drawn in its colour."""
    out, current, branch = [], ([], []), None
    for r in rows:
        b = r["branch"]
        x, y = float(r[key_x]) / scale_x, float(r[key_y]) / scale_y
        if b != branch and current[0]:
            out.append((branch, current))
            current = ([current[0][-1]], [current[1][-1]])
        branch = b
        current[0].append(x)
        current[1].append(y)
    if current[0]:
        out.append((branch, current))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    runs = [read_run(d) for d in args.runs]
    fig, axes = plt.subplots(len(runs), 4, figsize=(18, 3.6 * len(runs)), squeeze=False)
    for row, (family, rows, R) in zip(axes, runs):
        F_scale = max(abs(float(r["F_N_N"])) for r in rows) or 1.0
        for ax, (kx, ky, sx, sy, xl, yl) in zip(
            row,
            [
                ("h_m", "F_N_N", R, 1e-3, "approach h / R", "normal force F_N [mN]"),
                ("h_m", "a_m", R, R, "approach h / R", "contact radius a / R"),
                ("u_t_m", "F_T_N", R, 1e-3, "tangential displacement u_t / R", "tangential force F_T [mN]"),
            ],
        ):
            seen = set()
            for branch, (x, y) in segments(rows, kx, ky, sx, sy):
                ax.plot(x, y, color=BRANCH_COLOURS.get(branch, "k"), lw=1.6,
                        label=branch if branch not in seen else None)
                seen.add(branch)
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            ax.grid(alpha=0.3)
            ax.axhline(0, color="k", lw=0.5)
        breaks = [r for r in rows if r["bond"] == "broken"]
        if breaks:
            b = breaks[0]
            row[0].plot(float(b["h_m"]) / R, float(b["F_N_N"]) / 1e-3, "kx", ms=9, label="bond broken")
        row[0].set_title(f"{family}: F_max = {F_scale * 1e3:.3g} mN")
        # Close-up of the bonded tension branch, which is small against F_max.
        pull_off = max(0.0, -min(float(r["F_N_N"]) for r in rows))
        zoom = row[3]
        if pull_off > 0:
            seen = set()
            near = [r for r in rows if r["branch"] == "tension"]
            lo = min(float(r["h_m"]) for r in near) / R
            hi = max(float(r["h_r_m"]) for r in near) / R
            pad = 0.3 * (hi - lo) + 1e-9
            for branch, (x, y) in segments(rows, "h_m", "F_N_N", R, 1e-3):
                zoom.plot(x, y, color=BRANCH_COLOURS.get(branch, "k"), lw=1.6,
                          label=branch if branch not in seen else None)
                seen.add(branch)
            zoom.set_xlim(lo - pad, hi + pad)
            zoom.set_ylim(-1.6 * pull_off / 1e-3, 3.0 * pull_off / 1e-3)
            zoom.set_title(f"bonded tension: pull-off {pull_off * 1e3:.3g} mN")
        else:
            zoom.text(0.5, 0.5, "no bond in this family", ha="center", va="center", transform=zoom.transAxes)
            zoom.set_title("bonded tension")
        zoom.set_xlabel("approach h / R")
        zoom.set_ylabel("normal force F_N [mN]")
        zoom.grid(alpha=0.3)
        zoom.axhline(0, color="k", lw=0.5)
        row[0].legend(fontsize=8)
        row[1].set_title("contact radius")
        row[2].set_title("tangential (Mindlin spring, Coulomb cap)")
    fig.tight_layout()
    # Write under a temporary name and rename: never a half-written PNG.
    out_dir = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(out_dir, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=out_dir)
    os.close(fd)
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, args.out)
    print(f"plot_law_test: wrote {args.out}")


if __name__ == "__main__":
    main()
