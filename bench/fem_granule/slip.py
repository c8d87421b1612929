"""Radial slip at the plate and the stick zone of the plate test (issue 4,
friction effect): reads the VTU states of bench/fem_granule/run.sh's runs at
h/R = 0.2 and 0.3 (friction runs mu 0 / 0.1 and the plate runs mu 0.3, all
with output.vtu_every = 10, the same step sequence) and, for the surface points
in contact (current z < 0: penalty contact) in both states, the radial slip
s = u_r(0.3) - u_r(0.2) of each material point over that increment (the plate
does not move radially, so this is the slip on it). The stick
zone is the central part where |s| < 0.2 |s(mu = 0)| at the same radius. Usage: slip.py OUT [MESH]
(prints a markdown table, also in OUT/slip.md; tables.py includes it)."""
import base64
import math
import os
import re
import struct
import sys
import zlib


def read_vtu(path):
    """Points and point arrays of a deal.II VTU (binary, zlib-compressed,
    Float32/Int32/UInt8 blocks): {'points': [(x, y, z)], name: [values]}."""
    text = open(path).read()
    out = {}
    for m in re.finditer(r'<DataArray type="(\w+)"([^>]*)format="binary">\s*([^<]*)</DataArray>', text):
        typ, attrs, data = m.group(1), m.group(2), m.group(3).strip()
        name = re.search(r'Name="([^"]+)"', attrs)
        ncomp = re.search(r'NumberOfComponents="(\d+)"', attrs)
        nb = struct.unpack("<I", base64.b64decode(data[:8] + "====")[:4])[0]
        hlen = 4 * (3 + nb)
        hchars = 4 * math.ceil(hlen / 3)
        header = struct.unpack("<%dI" % (3 + nb), base64.b64decode(data[:hchars])[:hlen])
        raw = base64.b64decode(data[hchars:])
        blob, pos = b"", 0
        for size in header[3:]:
            blob += zlib.decompress(raw[pos:pos + size])
            pos += size
        fmt = {"Float32": "f", "Float64": "d", "Int32": "i", "UInt8": "B", "Int64": "q"}[typ]
        vals = struct.unpack("<%d%s" % (len(blob) // struct.calcsize(fmt), fmt), blob)
        k = int(ncomp.group(1)) if ncomp else 1
        key = name.group(1) if name else "points"
        out[key] = [vals[i:i + k] for i in range(0, len(vals), k)] if k > 1 else list(vals)
    return out


def state_at(run_dir, h_over_R):
    """The VTU of run_dir written at h/R (from solution.pvd)."""
    pvd = open(os.path.join(run_dir, "solution.pvd")).read()
    for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd):
        if abs(float(t) - h_over_R) < 1e-9:
            return read_vtu(os.path.join(run_dir, f))
    return None


def surface_points(state, R):
    """{reference r/R (rounded): (current r, current z, u_r)} of the points on
    the granule surface. fem/output.cpp places each VTU point at X + u with X
    on the solver's curved geometry (the sphere; tests/fem/test_output.cpp);
    VTUs written before that had X' on the straight-sided (Q1) cell, an edge
    midpoint off the sphere by the sagitta (l^2 / 8R, 3e-4 R on medium at the
    pole). Either way X is projected radially from the centre (0, R) onto the
    sphere (exact for vertices and edge midpoints; for the current VTU only the
    single-precision rounding of the file's points)."""
    out = {}
    for p, u in zip(state["points"], state["displacement_m"]):
        X = (p[0] - u[0], p[1] - u[1])
        d = math.hypot(X[0], X[1] - R)
        if d > R * (1 - 2e-3):
            k = R / d
            out[round(X[0] * k / R, 7)] = (X[0] * k + u[0], R + (X[1] - R) * k + u[1], u[0])
    return out


def slip_profile(run_dir, R, h0=0.2, h1=0.3):
    """(outermost contact point r/R at h1, [(r/R at h1, slip/R)]) of the surface points in contact
    (penetrating the plate at z = 0: penalty contact) at both h0 and h1; slip = u_r(h1) - u_r(h0)."""
    s0, s1 = state_at(run_dir, h0), state_at(run_dir, h1)
    if s0 is None or s1 is None:
        return None
    p0, p1 = surface_points(s0, R), surface_points(s1, R)
    pts = sorted((p1[k][0] / R, (p1[k][2] - p0[k][2]) / R) for k in p1 if k in p0 and p0[k][1] < 0 and p1[k][1] < 0)
    a = max((q[0] for q in p1.values() if q[1] < 0), default=0.0) / R
    return a, pts


def interpolate(profile, r):
    """The slip of profile [(r, s)] at r (linear; 0 beyond its ends)."""
    for (r0, s0), (r1, s1) in zip(profile, profile[1:]):
        if r0 <= r <= r1:
            return s0 + (s1 - s0) * (r - r0) / (r1 - r0)
    return 0.0


def summary_row(label, prof, frictionless):
    """Markdown row: slip magnitudes in units of the contact size, and against
    the frictionless run's slip at the same radius: the stick zone is the
    central part where |s| < 0.2 |s(mu = 0)|."""
    a, pr = prof
    smax = max(abs(s) for _, s in pr)
    at_half = min(pr, key=lambda q: abs(q[0] - 0.5 * a))
    ratio, stick = "", ""
    if frictionless is not None:
        s0 = interpolate(frictionless[1], at_half[0])
        ratio = f"{at_half[1] / s0:+.3f}" if s0 else ""
        c = 0.0
        for r, s in pr:
            s0r = interpolate(frictionless[1], r)
            if r > 0 and abs(s) >= 0.2 * abs(s0r):
                break
            c = r
        stick = f"{c / a:.2f}"
    return (f"| {label} | {a:.4f} | {len(pr)} | {smax / a:.2e} | {at_half[1] / a:+.2e} | {ratio} | {stick} |")


def slip_table(out, mesh="medium"):
    rows = ["| run | outermost contact point r/R at h/R 0.3 | contact points | max radial slip / a (h/R 0.2 → 0.3) | "
            "slip at r = a/2, / a | vs μ = 0 at a/2 | stick zone c/a (slip below 0.2 × the μ = 0 slip, in magnitude) |",
            "|---|---|---|---|---|---|---|"]
    for m in ("j2", "deshpande_fleck"):
        frictionless = None
        for mu in ("0", "0.1", "0.3"):
            d = os.path.join(out, f"friction_{m}_{mu}_{mesh}" if mu != "0.3" else f"plate_{m}_{mesh}")
            if not os.path.exists(os.path.join(d, "solution.pvd")):
                continue
            R = float(re.search(r"radius_m = ([0-9.eE+-]+)", open(os.path.join(d, "effective_case.toml")).read()).group(1))
            prof = slip_profile(d, R)
            if prof is None:
                continue
            if mu == "0":
                frictionless = prof
            rows.append(summary_row(f"{m}, μ = {mu}, {mesh}", prof, frictionless if mu != "0" else None))
    return "\n".join(rows)


def main():
    out = sys.argv[1]
    text = slip_table(out, sys.argv[2] if len(sys.argv) > 2 else "medium") + "\n"
    print(text)
    with open(os.path.join(out, "slip.md"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
