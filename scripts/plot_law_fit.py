#!/usr/bin/python3
"""Plot a greenbody-calibrate law run: every FE granule-pair curve (points)
against the fitted tabulated law driven through the same approach history
(lines, the DEM's implementation), in dimensionless F/F_max vs h/R, and the
residuals relative to each run's F_max.

usage: plot_law_fit.py RUN_DIR [--out FIGURE.png]   (default RUN_DIR/law_fit.png)
"""
import os

from plotting import plt, rows_by, run_dir_arguments, save_figure


def main():
    run, out = run_dir_arguments(__doc__, "law_fit.png")
    runs = rows_by(os.path.join(run, "law_fit_curves.csv"), "run")
    fig, (ax, res) = plt.subplots(1, 2, figsize=(12, 5))
    cmap = plt.get_cmap("viridis")
    for k, (name, rows) in enumerate(sorted(runs.items())):
        color = cmap(k / max(1, len(runs) - 1))
        x_max = float(rows[0]["h_max_over_R"])
        R = max(float(r["h_m"]) for r in rows) / x_max  # the run reached h_max = x_max R
        F_max = max(abs(float(r["F_N"])) for r in rows) or 1.0
        x = [float(r["h_m"]) / R for r in rows]
        F = [float(r["F_N"]) for r in rows]
        L = [float(r["law_F_N"]) for r in rows]
        ax.plot(x, F, "o", ms=3, color=color, label="FE h_max/R = %.3g" % x_max)
        ax.plot(x, L, "-", lw=1, color=color)
        res.plot(x, [(l - f) / F_max for l, f in zip(L, F)], ".-", ms=3, lw=0.5, color=color)
    ax.set_xlabel("h / R")
    ax.set_ylabel("F [N]")
    ax.set_yscale("symlog", linthresh=1e-6)
    ax.set_title("FE pair runs (points) and the fitted law (lines)")
    ax.legend(fontsize=7)
    res.set_xlabel("h / R")
    res.set_ylabel("(F_law - F_FE) / F_max")
    res.axhline(0, color="k", lw=0.5)
    res.set_title("residuals")
    fig.tight_layout()
    save_figure(fig, out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
