#!/usr/bin/python3
"""A stand-in for greenbody-fem in the FE-runner tests: takes the same command
line (--set table.key=value ..., --out DIR), writes DIR/curve.csv of the
analytic plate-test surrogate of analytic_plate_model.h, and fails on request
(material.yield_stress_Pa <= 0) like a diverged run."""
import math
import os
import sys

args = sys.argv[1:]
values, out = {}, None
i = 0
while i < len(args):
    if args[i] == "--set":
        k, v = args[i + 1].split("=", 1)
        values[k] = v
        i += 2
    elif args[i] == "--out":
        out = args[i + 1]
        i += 2
    else:
        i += 1
E, nu = float(values["material.youngs_modulus_Pa"]), float(values["material.poisson_ratio"])
s0, H = float(values["material.yield_stress_Pa"]), float(values["material.hardening_modulus_Pa"])
R = float(values["geometry.radius_m"])
h_max = float(values["loading.h_max_over_R"]) * R
print("fake fem: R = %g, h_max = %g" % (R, h_max))
if s0 <= 0:
    print("Newton did not converge after 10 cutbacks", flush=True)
    sys.exit(1)
Es = E / (1 - nu * nu)


def force(h):
    a2 = 1.43 * R * h
    sigma = s0 + H * 0.2 * math.sqrt(a2) / R
    return min(4.0 / 3.0 * Es * math.sqrt(R) * (h / 2) ** 1.5, 3 * math.pi * sigma * a2)


rows = [(h_max * k / 400, force(h_max * k / 400), "load") for k in range(401)]
F_max = rows[-1][1]
h_r = max(0.0, h_max - 2 * 3 * F_max / (4 * Es * math.sqrt(1.43 * R * h_max)))
rows += [(h_r + (h_max - h_r) * (1 - k / 200), F_max * (1 - k / 200) ** 1.5, "unload") for k in range(1, 201)]
os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "curve.csv.tmp"), "w") as f:
    f.write("h_m,F_N,a_m,phase,plastic_dissipation_J\n")
    for h, F, p in rows:
        f.write("%.17g,%.17g,0,%s,0\n" % (h, F, p))
os.replace(os.path.join(out, "curve.csv.tmp"), os.path.join(out, "curve.csv"))
