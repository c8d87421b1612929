#!/usr/bin/python3
"""Plot the granule fracture threshold of a greenbody-calibrate run (material
--fractures): a Weibull probability plot of the criterion values F_eq at the
measured fractures, each brought to the reference diameter by the fitted size
law, F_eq (D_ref/D)^k, against the fitted Weibull law (m, F_0); and F_eq
against the granule diameter with the fitted median F_0 (D/D_ref)^k ln2^(1/m).

Plotting positions: Bernard's median ranks (i - 0.3)/(n + 0.4) (ASTM C1239
uses (i - 0.5)/n for its plot; either is only for the eye, the fit is the
maximum likelihood of calibrate/law/granule_strength.h). On Weibull paper,
ln(-ln(1 - P)) = m (ln F - ln F_0) is a straight line.

usage: plot_weibull.py RUN_DIR [--out FIGURE.png]   (default RUN_DIR/weibull.png;
       reads RUN_DIR/fracture.toml and RUN_DIR/fracture_criterion.csv)
"""
import math
import os
import tomllib

from plotting import plt, rows_by, run_dir_arguments, save_figure


def main():
    run, out = run_dir_arguments(__doc__, "weibull.png")
    with open(os.path.join(run, "fracture.toml"), "rb") as f:
        fit = tomllib.load(f)["fracture"]
    m, F0, k = float(fit["weibull_modulus"]), float(fit["scale_N"]), float(fit["size_exponent"])
    D_ref = float(fit["reference_diameter_m"])
    rows = [r for group in rows_by(os.path.join(run, "fracture_criterion.csv"), "test_id").values() for r in group]
    F_ref = sorted(float(r["equivalent_force_at_reference_N"]) for r in rows)
    n = len(F_ref)
    P = [(i + 1 - 0.3) / (n + 0.4) for i in range(n)]

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax.plot([math.log(F * 1e3) for F in F_ref], [math.log(-math.log(1 - p)) for p in P], "o", color="tab:red",
            label=f"tests (n = {n}), F_eq (D_ref/D)^k")
    lo, hi = math.log(F_ref[0] * 0.95), math.log(F_ref[-1] * 1.05)
    xs = [lo + (hi - lo) * j / 50 for j in range(51)]
    ax.plot([x + math.log(1e3) for x in xs], [m * (x - math.log(F0)) for x in xs], "k-",
            label=f"ML fit: m = {m:.3g} ± {float(fit['weibull_modulus_standard_error']):.2g}, "
                  f"F_0 = {F0 * 1e3:.4g} ± {float(fit['scale_standard_error_N']) * 1e3:.2g} mN")
    ax.set_xlabel(f"ln(F_eq at D_ref = {D_ref * 1e6:.4g} µm / mN)")
    ax.set_ylabel("ln(-ln(1 - P))")
    ax.set_title("Weibull probability plot (Bernard median ranks)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)

    D = [float(r["granule_diameter_m"]) for r in rows]
    bx.plot([d * 1e6 for d in D], [float(r["equivalent_force_N"]) * 1e3 for r in rows], "o", color="tab:red",
            label="F_eq,FE at the fracture")
    bx.plot([d * 1e6 for d in D], [float(r["fracture_force_N"]) * 1e3 for r in rows], "x", color="tab:gray",
            label="measured plate force")
    d_lo, d_hi = min(D) * 0.95, max(D) * 1.05
    ds = [d_lo + (d_hi - d_lo) * j / 50 for j in range(51)]
    median = math.log(2.0) ** (1.0 / m)
    bx.plot([d * 1e6 for d in ds], [F0 * (d / D_ref) ** k * median * 1e3 for d in ds], "k-",
            label=f"fitted median F_0 (D/D_ref)^k ln2^(1/m), k = {k:.3g}")
    bx.set_xlabel("granule diameter D [µm]")
    bx.set_ylabel("force [mN]")
    bx.set_title(f"criterion {fit['criterion']}")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out, dpi=110)
    print(f"plot_weibull: wrote {out}")


if __name__ == "__main__":
    main()
