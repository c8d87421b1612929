"""Tables (markdown) and PNGs of bench/fem_granule/run.sh from the run
directories in OUT: pull-off vs h_max, the bond regime sweep, porous vs J2
plate test, friction (with the slip at the plate, slip.py), F ~ d^2, mesh
convergence. Usage: tables.py OUT"""
import csv
import json
import math
import os
import re
import sys
import tomllib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from plotting import plt, save_figure, write_text  # noqa: E402
from slip import read_vtu, slip_table  # noqa: E402


def load(out, name):
    d = os.path.join(out, name)
    if not os.path.exists(os.path.join(d, "summary.json")):
        return None
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(d, "effective_case.toml"), "rb") as f:
        s["case"] = tomllib.load(f)
    with open(os.path.join(d, "curve.csv"), newline="") as f:
        s["curve"] = [{k: (v if k == "phase" else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]
    gs = os.path.join(d, "granule_stress.csv")
    if os.path.exists(gs):
        with open(gs, newline="") as f:
            s["stress"] = list(csv.DictReader(f))
    return s


def e_star(s):
    """E* of the pair (two identical granules, Johnson 1985 sec. 4.2) = E / (2 (1 - nu^2))."""
    m = s["case"]["material"]
    return m["youngs_modulus_Pa"] / (2.0 * (1.0 - m["poisson_ratio"] ** 2))


def loading_force_at(s, h):
    """F on the loading branch at approach h (linear interpolation)."""
    c = [p for p in s["curve"] if p["phase"] == "load"]
    for p, q in zip(c, c[1:]):
        if p["h_m"] <= h <= q["h_m"]:
            return p["F_N"] + (q["F_N"] - p["F_N"]) * (h - p["h_m"]) / (q["h_m"] - p["h_m"])
    return float("nan")


def pulloff_table(out):
    rows = ["| h_max/R | mesh (dofs) | a_max/R | a_bond/R | F_max (N) | h at F = 0 (/R) | pull-off F (N) | F / σ_b πa_max² | F / σ_b A_bond | tensile work / (G_b A_bond) | wall (s) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for mesh in ("medium", "fine"):
        for H in ("0.05", "0.1", "0.2", "0.3"):
            s = load(out, f"pulloff_{mesh}_{H}")
            if s is None:
                continue
            R, b = s["radius_m"], s["case"]["bond"]
            a = s["a_max_m"]
            A = math.pi * s["bonded_radius_m"] ** 2
            h0 = next((p["h_m"] for p in s["curve"] if p["phase"] != "load" and p["F_N"] <= 0), float("nan"))
            rows.append(f"| {float(H):.2f} | {mesh} ({s['n_dofs']}) | {a / R:.4f} | {s['bonded_radius_m'] / R:.4f} | "
                        f"{s['F_max_N']:.4e} | {h0 / R:.4f} | "
                        f"{s['pull_off_force_N']:.4e} | {s['pull_off_force_N'] / (b['strength_Pa'] * math.pi * a * a):.3f} | "
                        f"{s['pull_off_force_N'] / (b['strength_Pa'] * A):.3f} | "
                        f"{s['work_of_separation_J'] / (b['separation_energy_J_m2'] * A):.4f} | {s['wall_time_s']:.0f} |")
    return "\n".join(rows)


def lefm_pull_off(unbonded, Es, G, a_max):
    """Pull-off of the bonded contact by LEFM on the unloaded granule (JKR's
    construction for any axisymmetric profile, Maugis 2000 sec. 5.2): a bonded
    radius c carries F = F_u(c) - sqrt(8 pi E* G c^3), F_u(c) the unbonded
    unloading force at contact radius c (from the unbonded run on the same
    mesh; below its last contact sample, Hertz-like F_u ~ c^3). The most
    tensile value over c <= a_max is the pull-off (stable under approach
    control). Samples with a < 0.1 a_max are not used: just before release
    the contact radius (the interpolated zero of the gap) of a nearly point
    contact is below one contact face and not resolved (medium: a = 0.005 R
    at F = 3e-7 N, F/a^3 ten times the Hertz value of its neighbours), and a
    line from there would overstate F_u(c) over the whole range; F_u ~ c^3
    below the smallest kept sample, as before. Returns (F_pull, c)."""
    pts = sorted((p["a_m"], p["F_N"]) for p in unbonded["curve"]
                 if p["phase"] == "unload" and p["a_m"] >= 0.1 * a_max)
    if not pts:
        return float("nan"), float("nan")
    best = (-1.0, 0.0)
    for i in range(1, 2001):
        c = a_max * i / 2000
        if c <= pts[0][0]:
            Fu = pts[0][1] * (c / pts[0][0]) ** 3
        elif c >= pts[-1][0]:
            Fu = pts[-1][1]
        else:
            j = next(k for k in range(1, len(pts)) if pts[k][0] >= c)
            (a0, F0), (a1, F1) = pts[j - 1], pts[j]
            Fu = F0 + (F1 - F0) * (c - a0) / (a1 - a0) if a1 > a0 else F1
        T = math.sqrt(8 * math.pi * Es * G * c ** 3) - Fu
        if T > best[0]:
            best = (T, c)
    return best


def work_returned(s):
    """Work the pair gives back from h_max to the end of the run, int F d(-h)
    over every step after loading (tension counts negative); as
    tests/fem/test_bond.cpp work_returned."""
    c = s["curve"]
    k = 0
    while k + 1 < len(c) and c[k + 1]["phase"] == "load":
        k += 1
    return sum(0.5 * (c[i - 1]["F_N"] + c[i]["F_N"]) * (c[i - 1]["h_m"] - c[i]["h_m"]) for i in range(k + 1, len(c)))


def energy_rows(out, prefix="energy_G", unbonded_name="energy_unbonded", suffix=""):
    unbonded = load(out, unbonded_name)
    res = []
    for name in sorted(os.listdir(out)):
        if not name.startswith(prefix) or not name.endswith(suffix) or not os.path.isdir(os.path.join(out, name)):
            continue
        s = load(out, name)
        if s is None or s["pull_off_force_N"] <= 0:
            continue
        b = s["case"]["bond"]
        sb, G = b["strength_Pa"], b["separation_energy_J_m2"]
        Es, a, F = e_star(s), s["a_max_m"], s["pull_off_force_N"]
        # the unloaded, plastically flattened contact is a sphere of radius R_p
        # in elastic contact (Johnson 1985 sec. 6.5: F_max = 4 E* a_max^3 / (3 R_p))
        Rp = 4.0 * Es * a ** 3 / (3.0 * s["F_max_N"])
        # Maugis (1992) parameter of that sphere, K = 4 E* / 3
        lam = 2.0 * sb * (Rp / (math.pi * G * (4.0 * Es / 3.0) ** 2)) ** (1.0 / 3.0)
        # bonded radius at the pull-off (the row of the most tensile force)
        pk = min(s["curve"], key=lambda p: p["F_N"])
        c = pk["bonded_radius_m"]
        res.append(dict(G=G, sb=sb, psi=Es * G / (sb * sb * a), a=a, R=s["radius_m"], F=F, Rp=Rp, lam=lam, c=c,
                        strength=F / (sb * math.pi * a * a), jkr=F / (1.5 * math.pi * G * Rp),
                        kendall_a=F / math.sqrt(8 * math.pi * Es * G * a ** 3),
                        kendall_c=F / math.sqrt(8 * math.pi * Es * G * c ** 3) if c > 0 else float("nan"),
                        lefm=lefm_pull_off(unbonded, Es, G, a) if unbonded else (float("nan"), float("nan")),
                        W=s["work_of_separation_J"] / (G * math.pi * s["bonded_radius_m"] ** 2),
                        # energy balance against the unbonded unloading from the same h_max,
                        # and the extra plastic dissipation of the bonded run after h_max
                        W_balance=(work_returned(unbonded) - work_returned(s)) / (G * math.pi * s["bonded_radius_m"] ** 2)
                        if unbonded else float("nan"),
                        dD=(s["curve"][-1]["plastic_dissipation_J"] - unbonded["curve"][-1]["plastic_dissipation_J"])
                        / (G * math.pi * s["bonded_radius_m"] ** 2) if unbonded else float("nan"),
                        E_star=Es, Fmax=s["F_max_N"], name=name, mesh=s["refinement"],
                        wall=s["wall_time_s"], dofs=s["n_dofs"]))
    res.sort(key=lambda r: r["G"])
    return res


def energy_table(res):
    rows = ["| G_b (J/m²) | E*G_b/(σ_b² a_max) | Maugis λ (R_p) | R_p/R | pull-off F (N) | F / σ_b πa_max² | F / (1.5π G_b R_p) | F / F_LEFM | c/R at pull-off: FE, LEFM | F / Kendall(a_max) | F / Kendall(c) | d ln F / d ln G_b | tensile work / (G_b A_bond) | wall (s) |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    prev = None
    for r in res:
        ex = f"{math.log(r['F'] / prev['F']) / math.log(r['G'] / prev['G']):.3f}" if prev else ""
        rows.append(f"| {r['G']:g} | {r['psi']:.3g} | {r['lam']:.2f} | {r['Rp'] / r['R']:.2f} | {r['F']:.4e} | {r['strength']:.4f} | "
                    f"{r['jkr']:.3f} | {r['F'] / r['lefm'][0]:.3f} | {r['c'] / r['R']:.3f}, {r['lefm'][1] / r['R']:.3f} | "
                    f"{r['kendall_a']:.3f} | {r['kendall_c']:.3f} | {ex} | {r['W']:.3f} | {r['wall']:.0f} |")
        prev = r
    return "\n".join(rows)


def energy_png(res, out):
    if not res:
        return
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    psi = [r["psi"] for r in res]
    ax.loglog(psi, [r["strength"] for r in res], "o-", label="F / (σ_b π a_max²)  (strength limit = 1)")
    ax.loglog(psi, [r["jkr"] for r in res], "s-", label="F / (1.5 π G_b R_p)  (JKR on the Hertzian R_p = 1)")
    ax.loglog(psi, [r["F"] / r["lefm"][0] for r in res], "^-", label="F / F_LEFM (unbonded unloading curve)")
    ax.axhline(1.0, color="k", lw=0.6)
    ax.set_xlabel("E* G_b / (σ_b² a_max)   (cohesive length / bonded radius)")
    ax.set_ylabel("pull-off force, normalised")
    ax.set_title("bonded pair, h_max/R = 0.1, σ_b = %.0f MPa" % (res[0]["sb"] / 1e6), fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "bond_regimes.png"))


# The regime sweep on the converged mesh (run.sh regime): regime parameter
# psi = E* G_b / (sigma_b^2 a_max), the cohesive length E* G_b / sigma_b^2
# over the bonded radius (issue 4: "separation energy large against
# sigma_b^2 a_max / E*" = psi >> 1, strength-controlled). Asymptotes, both as
# F / (sigma_b pi a_max^2): strength 1; energy (Griffith balance on the
# unloaded granule, lefm_pull_off) F_LEFM(G_b) / (sigma_b pi a_max^2).
def regime_rows(out, mesh):
    res = energy_rows(out, prefix="regime_G", unbonded_name=f"regime_unbonded_{mesh}", suffix=f"_{mesh}")
    for r in res:
        r["mesh"] = mesh  # the run name's, the key of its unbonded reference
    return res


def local_exponents(res):
    """d ln F / d ln G_b between successive points, at the geometric mean psi."""
    return [(math.sqrt(p["psi"] * q["psi"]), math.log(q["F"] / p["F"]) / math.log(q["G"] / p["G"]))
            for p, q in zip(res, res[1:])]


def regime_transition(out, res):
    """(psi where the asymptotes cross: F_LEFM = sigma_b pi a_max^2,
        psi where the measured d ln F / d ln G_b falls through 1/2, halfway
        between the energy (1) and the strength (0) exponents; log-interpolated)."""
    if not res:
        return float("nan"), float("nan")
    r0 = res[0]
    unbonded = load(out, f"regime_unbonded_{r0['mesh']}")
    strength = r0["sb"] * math.pi * r0["a"] ** 2
    cross = float("nan")
    # F_LEFM grows with G_b: bisect ln G on [1e-4, 1e2] J/m^2
    lo, hi = math.log(1e-4), math.log(1e2)
    f = lambda lg: lefm_pull_off(unbonded, r0["E_star"], math.exp(lg), r0["a"])[0] - strength  # noqa: E731
    if unbonded and f(lo) < 0 < f(hi):
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
        cross = r0["E_star"] * math.exp(0.5 * (lo + hi)) / (r0["sb"] ** 2 * r0["a"])
    measured = float("nan")
    ex = local_exponents(res)
    for (p0, e0), (p1, e1) in zip(ex, ex[1:]):
        if e0 >= 0.5 > e1:
            t = (e0 - 0.5) / (e0 - e1)
            measured = math.exp(math.log(p0) + t * (math.log(p1) - math.log(p0)))
            break
    return cross, measured


def regime_table(res):
    rows = ["| G_b (J/m²) | ψ = E*G_b/(σ_b² a_max) | mesh (dofs) | a_max/R | pull-off F (N) | F / σ_b πa_max² | F / F_LEFM | F_LEFM / σ_b πa_max² | F / (1.5π G_b R_p) | F / Kendall(a_max) | d ln F / d ln G_b | Maugis λ | c/R at pull-off: FE, LEFM | tensile work / (G_b A_bond) | energy balance / (G_b A_bond) | extra plastic dissipation / (G_b A_bond) | wall (s) |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    prev = None
    for r in res:
        if prev and prev["mesh"] != r["mesh"]:
            prev = None  # the exponent between runs on one mesh only
        ex = f"{math.log(r['F'] / prev['F']) / math.log(r['G'] / prev['G']):.3f}" if prev else ""
        strength = r["sb"] * math.pi * r["a"] ** 2
        rows.append(f"| {r['G']:g} | {r['psi']:.3g} | {r['mesh']} ({r['dofs']}) | {r['a'] / r['R']:.4f} | {r['F']:.4e} | "
                    f"{r['strength']:.4f} | {r['F'] / r['lefm'][0]:.3f} | {r['lefm'][0] / strength:.4f} | {r['jkr']:.3f} | "
                    f"{r['kendall_a']:.3f} | {ex} | {r['lam']:.2f} | {r['c'] / r['R']:.3f}, {r['lefm'][1] / r['R']:.3f} | "
                    f"{r['W']:.4f} | {r['W_balance']:.4f} | {r['dD']:+.4f} | {r['wall']:.0f} |")
        prev = r
    return "\n".join(rows)


REGIME_COLUMNS = ["mesh", "n_dofs", "sigma_b_Pa", "G_b_J_m2", "psi", "a_max_m", "F_max_N", "R_p_m", "pull_off_force_N",
                  "F_over_sigma_b_pi_a2", "F_LEFM_N", "F_over_F_LEFM", "F_over_JKR_R_p", "F_over_Kendall_a_max",
                  "maugis_lambda", "c_at_pull_off_m", "c_LEFM_m", "tensile_work_over_G_b_A_bond",
                  "energy_balance_over_G_b_A_bond", "extra_plastic_dissipation_over_G_b_A_bond", "wall_time_s"]


def regime_csv(res, path):
    lines = [",".join(REGIME_COLUMNS)]
    for r in res:
        v = [r["mesh"], r["dofs"], r["sb"], r["G"], r["psi"], r["a"], r["Fmax"], r["Rp"], r["F"], r["strength"],
             r["lefm"][0], r["F"] / r["lefm"][0], r["jkr"], r["kendall_a"], r["lam"], r["c"], r["lefm"][1], r["W"],
             r["W_balance"], r["dD"], r["wall"]]
        lines.append(",".join(x if isinstance(x, str) else f"{x:.10g}" for x in v))
    write_text(path, "\n".join(lines) + "\n")


def regime_png(out, res, fine, path):
    """F / (sigma_b pi a_max^2) vs psi: the FE points, the strength asymptote
    (1), the Griffith/LEFM asymptote on the unloaded granule and its Maugis-DMT
    end (4/3 of it), Kendall's flat punch at a_max (for contrast)."""
    if not res:
        return
    r0 = res[0]
    unbonded = load(out, f"regime_unbonded_{r0['mesh']}")
    strength = r0["sb"] * math.pi * r0["a"] ** 2
    psis = [min(r["psi"] for r in res) / 3 * (max(r["psi"] for r in res) * 9 / min(r["psi"] for r in res)) ** (i / 80)
            for i in range(81)]
    G_of = lambda p: p * r0["sb"] ** 2 * r0["a"] / r0["E_star"]  # noqa: E731
    lefm = [lefm_pull_off(unbonded, r0["E_star"], G_of(p), r0["a"])[0] / strength for p in psis]
    kendall = [math.sqrt(8 * math.pi * r0["E_star"] * G_of(p) * r0["a"] ** 3) / strength for p in psis]
    fig, ax = plt.subplots(figsize=(6.6, 4.4))
    ax.loglog(psis, [1.0] * len(psis), "k-", lw=1.2, label="strength limit σ_b π a_max²")
    ax.loglog(psis, lefm, "b-", lw=1.2, label="Griffith/LEFM on the unloaded granule F_LEFM (JKR-type)")
    ax.loglog(psis, [4.0 / 3.0 * x for x in lefm], "b:", lw=1.0, label="4/3 F_LEFM (Maugis DMT end)")
    ax.loglog(psis, kendall, "g--", lw=0.8, label="Kendall flat punch sqrt(8π E* G_b a_max³) (not applicable)")
    ax.loglog([r["psi"] for r in res], [r["strength"] for r in res], "ro", label=f"FE, {r0['mesh']} ({r0['dofs']} dofs)")
    if fine:
        ax.loglog([r["psi"] for r in fine], [r["strength"] for r in fine], "ks", mfc="none", ms=9,
                  label=f"FE, fine ({fine[0]['dofs']} dofs)")
    cross, measured = regime_transition(out, res)
    if not math.isnan(cross):
        ax.axvline(cross, color="0.5", lw=0.6, ls="--")
        ax.annotate(f"asymptotes cross ψ = {cross:.2g}", (cross, 0.05), fontsize=7, rotation=90, ha="right")
    ax.set_ylim(min(min(lefm), min(r["strength"] for r in res)) / 1.5, 2.5)
    ax.set_xlabel("ψ = E* G_b / (σ_b² a_max)")
    ax.set_ylabel("pull-off F / (σ_b π a_max²)")
    ax.set_title(f"bonded J2 pair, h_max/R = 0.1, σ_b = {r0['sb'] / 1e6:.0f} MPa, G_b swept", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    save_figure(fig, path)


def regime_report(out):
    """The regime sweep's table (markdown), regime.csv and regime.png in OUT
    (PNG also beside this script) when its runs exist; '' otherwise."""
    res, fine = regime_rows(out, "medium"), regime_rows(out, "fine")
    if not res:
        return ""
    regime_csv(res + fine, os.path.join(out, "regime.csv"))
    for path in (os.path.join(out, "regime.png"), os.path.join(os.path.dirname(os.path.abspath(__file__)), "regime.png")):
        regime_png(out, res, fine, path)
    cross, measured = regime_transition(out, res)
    return (regime_table(res + fine) + f"\n\nasymptotes cross (F_LEFM = σ_b π a_max²) at ψ = {cross:.3g}; "
            f"measured d ln F / d ln G_b = 1/2 at ψ = {measured:.3g}")


def first_vtu_at(run_dir, h_over_R):
    """Path of the first VTU written at h/R (solution.pvd), or None."""
    pvd = os.path.join(run_dir, "solution.pvd")
    if not os.path.exists(pvd):
        return None
    for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', open(pvd).read()):
        if abs(float(t) - h_over_R) < 1e-9:
            return os.path.join(run_dir, f)
    return None


PLATE_LABEL = {"j2": "J2 (σ_y 5 MPa, H 50 MPa)", "deshpande_fleck": "Deshpande–Fleck, D0 = 0.48"}


def plate_table(out):
    """Porous vs J2 plate test, mu 0.3, to h/D 0.2, unload, reload (run.sh plate)."""
    rows = ["| model | mesh (dofs) | F at h/D 0.05 (N) | h/D 0.1 | h/D 0.15 | h/D 0.2 (F_max) | residual approach h_r/D | "
            "reload F(h_max) / F_max − 1 | relative density at h_max: pole (max), mean | Newton its / steps / cutbacks | wall (s) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for mesh in ("coarse", "medium"):
        for m in ("deshpande_fleck", "j2"):
            s = load(out, f"plate_{m}_{mesh}")
            if s is None:
                continue
            D = 2 * s["radius_m"]
            F = [loading_force_at(s, x * D) for x in (0.05, 0.1, 0.15, 0.2)]
            reload = [p for p in s["curve"] if p["phase"] == "reload"]
            rel = f"{reload[-1]['F_N'] / F[3] - 1:+.2e}" if reload else ""
            dens = ""
            if m == "deshpande_fleck" and s.get("stress"):
                D0 = s["case"]["material"]["initial_relative_density"]
                V0 = 4.0 / 3.0 * math.pi * s["radius_m"] ** 3
                at_max = next(r for r in s["stress"] if abs(float(r["h_m"]) - 0.2 * D) < 1e-9 * D)
                vtu = first_vtu_at(os.path.join(out, f"plate_{m}_{mesh}"), 0.4)
                pole = f"{max(read_vtu(vtu)['relative_density']):.4f}" if vtu else "?"
                dens = f"{pole}, {D0 * V0 / float(at_max['volume_m3']):.4f} (from {D0})"
            rows.append(f"| {m} | {mesh} ({s['n_dofs']}) | {F[0]:.4e} | {F[1]:.4e} | {F[2]:.4e} | {F[3]:.4e} | "
                        f"{s['residual_approach_m'] / D:.4f} | {rel} | {dens} | "
                        f"{s['newton_iterations']} / {s['steps']} / {s['cutbacks']} | {s['wall_time_s']:.0f} |")
            ax.plot([p["h_m"] / D for p in s["curve"]], [p["F_N"] * 1e3 for p in s["curve"]],
                    ".-" if mesh == "medium" else ":", ms=3, label=PLATE_LABEL[m] + ", " + mesh)
    ax.set_xlabel("plate approach h / D")
    ax.set_ylabel("F (mN)")
    ax.set_title("plate test, μ = 0.3, load – unload – reload", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "plate_porous_vs_j2.png"))
    return "\n".join(rows)


def friction_table(out):
    """F at h/R 0.3 for mu 0 / 0.1 (run.sh friction) and 0.3 (step 30 of the plate run), both models."""
    rows = ["| model | μ | mesh (dofs) | F at h/R 0.3 (N) | vs μ = 0 | a/R | wall (s) |", "|---|---|---|---|---|---|---|"]
    for mesh in ("coarse", "medium", "fine"):
        for m in ("j2", "deshpande_fleck"):
            F0 = None
            for mu in ("0", "0.1", "0.3"):
                mu3 = f"plate_{m}_{mesh}" if mesh != "fine" else f"friction_{m}_0.3_fine"
                s = load(out, f"friction_{m}_{mu}_{mesh}" if mu != "0.3" else mu3)
                if s is None:
                    continue
                R = s["radius_m"]
                pt = next((p for p in s["curve"] if p["phase"] == "load" and abs(p["h_m"] - 0.3 * R) < 1e-9 * R), None)
                if pt is None:
                    continue
                F0 = pt["F_N"] if mu == "0" else F0
                rel = f"{100 * (pt['F_N'] / F0 - 1):+.3f} %" if F0 else ""
                wall = f"{s['wall_time_s']:.0f}" if mu != "0.3" else "(plate run)"
                rows.append(f"| {m} | {mu} | {mesh} ({s['n_dofs']}) | {pt['F_N']:.5e} | {rel} | {pt['a_m'] / R:.4f} | {wall} |")
    return "\n".join(rows)


def scaling_table(out):
    """F ~ d^2 at fixed h/D: the R 25 um run vs the plate run (R 50 um), same h/R steps."""
    rows = ["| model | mesh | D (µm) | h/D | F (N) | F / D² (N/m²) | vs D = 100 µm |", "|---|---|---|---|---|---|---|"]
    for mesh in ("coarse", "medium"):
        ref, small = load(out, f"plate_j2_{mesh}"), load(out, f"scaling_j2_R25um_{mesh}")
        if ref is None or small is None:
            continue
        for x in (0.025, 0.05):
            Fr = loading_force_at(ref, x * 2 * ref["radius_m"])
            Fs = loading_force_at(small, x * 2 * small["radius_m"])
            kr, ks = Fr / (2 * ref["radius_m"]) ** 2, Fs / (2 * small["radius_m"]) ** 2
            rows.append(f"| j2 | {mesh} | {2e6 * ref['radius_m']:.0f} | {x} | {Fr:.6e} | {kr:.8e} | |")
            rows.append(f"| j2 | {mesh} | {2e6 * small['radius_m']:.0f} | {x} | {Fs:.6e} | {ks:.8e} | {ks / kr - 1:+.1e} |")
    return "\n".join(rows)


def convergence_table(out):
    """Loading branch of the plate test (mu 0.3) on coarse / medium (the plate runs) and fine
    (run.sh fine, to h/D 0.15; else run.sh convergence, to h/D 0.05)."""
    xs = (0.05, 0.1, 0.15, 0.2)
    rows = ["| model | mesh (dofs) | " + " | ".join(f"F at h/D {x} (N), vs fine" for x in xs) + " |",
            "|---|---|" + "---|" * len(xs)]
    for m in ("j2", "deshpande_fleck"):
        fine = load(out, f"friction_{m}_0.3_fine") or load(out, f"convergence_{m}_fine")
        for mesh in ("coarse", "medium", "fine"):
            s = fine if mesh == "fine" else load(out, f"plate_{m}_{mesh}")
            if s is None:
                continue
            D = 2 * s["radius_m"]
            cells = []
            for x in xs:
                F = loading_force_at(s, x * D)
                Ff = loading_force_at(fine, x * D) if fine else float("nan")
                cells.append("" if math.isnan(F) else f"{F:.5e}" + ("" if math.isnan(Ff) else f", {100 * (F / Ff - 1):+.2f} %"))
            rows.append(f"| {m} | {mesh} ({s['n_dofs']}) | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main():
    out = sys.argv[1]
    res = energy_rows(out)
    energy_png(res, out)
    text = "\n\n".join(["## pull-off vs h_max (strength-controlled)", pulloff_table(out),
                        "## bond regime sweep (medium, run.sh regime)", regime_report(out),
                        "## bond regime sweep (coarse + 2 pole levels, run.sh energy)", energy_table(res),
                        "## porous vs J2 plate test", plate_table(out), "## friction", friction_table(out),
                        "## radial slip at the plate, stick zone", slip_table(out),
                        "## F ~ d^2", scaling_table(out), "## mesh convergence (plate test, loading, μ 0.3)",
                        convergence_table(out)]) + "\n"
    print(text)
    write_text(os.path.join(out, "tables.md"), text)


if __name__ == "__main__":
    main()
