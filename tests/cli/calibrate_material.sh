#!/usr/bin/env bash
# usage: calibrate_material.sh GREENBODY_CALIBRATE SCRATCH_DIR SOURCE_DIR
# `material` with fit.model = j2 / compare through the stand-in FE solver
# tests/calibrate/fake_fem.py (its plate curve ignores alpha, so the porous
# fit there cannot determine alpha and must say so), the PNG it writes, and
# bad fit.* values.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup calibrate scratch src -- "$@"
tests="$src/examples/powder_A/granule_tests/plate_tests.csv"
fake="$src/tests/calibrate/fake_fem.py"

expect 0 "material --print-defaults documents fit.model and its values" \
  "model = \"j2\"|deshpande_fleck|compare|initial_relative_density|yield_surface_alpha" -- \
  "$calibrate" material --print-defaults
expect 2 "material: an unknown fit.model is refused, naming the key and the choices" \
  "fit.model|porous|j2|deshpande_fleck|compare" -- \
  "$calibrate" material --tests "$tests" --set fem.executable="$fake" --set fit.model=porous --out bad_model
expect 0 "material: nothing written to --out on a bad fit.model" "" -- bash -c "[ ! -e bad_model ]"
expect 2 "material: a held alpha needs a value" "fit.yield_surface_alpha" -- \
  "$calibrate" material --tests "$tests" --set fem.executable="$fake" --set fit.model=deshpande_fleck \
  --set fit.fit_yield_surface_alpha=false --out bad_alpha
expect 2 "material: the initial relative density must lie in (0, 1]" "fit.initial_relative_density" -- \
  "$calibrate" material --tests "$tests" --set fem.executable="$fake" --set fit.initial_relative_density=1.5 \
  --out bad_density

have_matplotlib=0
/usr/bin/python3 -c "import matplotlib" 2>/dev/null && have_matplotlib=1

# Three iterations leave H at its start, 3.67e5 +- 8.76e5 Pa: a standard
# error above the value, so H (and the fit) is reported not identifiable.
expect 0 "material (j2, the default): fit through the stand-in" "material: E =|(j2, NOT identifiable)" -- \
  "$calibrate" material --tests "$tests" --set fem.executable="$fake" --set fit.max_iterations=3 --out j2
expect 0 "material (j2): H with its standard error above its value is flagged" \
  "hardening_modulus_Pa is not identifiable: its standard error" -- cat j2/fit_report.json
expect 0 "material (j2): the report names the model" "\"model\": \"j2\"|\"fit_model\": \"j2\"" -- cat j2/fit_report.json
if [[ $have_matplotlib -eq 1 ]]; then
  expect 0 "material: draws material_fit.png itself (a PNG)" "" -- bash -c "[ \"\$(head -c 4 j2/material_fit.png | tail -c 3)\" = PNG ]"
else
  echo "note: /usr/bin/python3 has no matplotlib: checking the warning instead of the PNG"
  expect 0 "material: without matplotlib it warns and goes on" "no PNG plots" -- \
    "$calibrate" material --tests "$tests" --set fem.executable="$fake" --set fit.max_iterations=3 --out j2b
fi

expect 0 "material compare: fits both, reports both BIC, keeps one" \
  "compare: fitting j2|compare: fitting deshpande_fleck|compare: chosen" -- \
  "$calibrate" material --tests "$tests" --set fem.executable="$fake" --set fit.max_iterations=3 \
  --set fit.model=compare --out cmp
expect 0 "compare: both fit reports and curves are written" "" -- bash -c \
  "[ -s cmp/fit_report_j2.json ] && [ -s cmp/fit_report_deshpande_fleck.json ] && [ -s cmp/fit_curves_j2.csv ] && [ -s cmp/fit_curves_deshpande_fleck.csv ]"
expect 0 "compare: fit_report.json ranks them by BIC" "\"comparison\"|\"criterion\": \"BIC|\"better\"|\"delta_bic\"" -- \
  cat cmp/fit_report.json
# The stand-in ignores alpha: the porous fit has a zero Jacobian column, so
# alpha is reported not identifiable (never a crash), and with the same cost
# and one more parameter the porous model loses.
expect 0 "compare: alpha the data cannot see is reported not identifiable" \
  "\"yield_surface_alpha\"|not identifiable|\"model\": \"deshpande_fleck\"" -- cat cmp/fit_report_deshpande_fleck.json
expect 0 "compare: equal fits go to the model with fewer parameters" "\"better\": \"j2\"" -- cat cmp/fit_report.json
expect 0 "compare: material.toml is the chosen model's [material] table" "[material]|model = \"j2\"|# compare:" -- \
  cat cmp/material.toml
if [[ $have_matplotlib -eq 1 ]]; then
  expect 0 "compare: material_fit.png drawn" "" -- bash -c "[ \"\$(head -c 4 cmp/material_fit.png | tail -c 3)\" = PNG ]"
fi
# -- material --fractures: the Weibull threshold at the fitted material.
# Synthetic fractures drawn from a known Weibull law of the DEM's criterion
# (m = 8, F_0 at D_ref = 100 um, volume scaling k = 2 - 3/m; seeded): the
# stand-in's plate run at j2's fitted material gives F_eq(h/R) (criterion
# evaluated here from its definition, F_eq = (2 pi R^2/3)(sigma_1 - sigma_3)
# of the Love-Weber stress on the undeformed volume), each drawn threshold
# is turned into the approach where the granule reaches it. The fit must
# recover m and F_0 within 3 standard errors of the ML estimator for n tests
# (asymptotic: SE(m) = sqrt(6)/pi m/sqrt(n), SE(F_0)/F_0 = 1.053/(m sqrt(n))).
n_fractures=60
/usr/bin/python3 - "$fake" j2/material.toml "$n_fractures" > fractures_synthetic.csv 3> fractures_truth.csv <<'PY'
import csv, math, os, random, subprocess, sys, tempfile, tomllib
fake, material, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
mat = tomllib.load(open(material, "rb"))["material"]
R = 50e-6
with tempfile.TemporaryDirectory() as d:
    sets = ["contact.kind=plate", "geometry.radius_m=%r" % R, "loading.h_max_over_R=0.58"]
    sets += ["material.%s=%s" % (k, v) for k, v in mat.items() if not isinstance(v, str)]
    subprocess.run([fake] + [a for s in sets for a in ("--set", s)] + ["--out", d], check=True,
                   stdout=subprocess.DEVNULL)
    rows = [r for r in csv.DictReader(open(os.path.join(d, "granule_stress.csv"))) if r["phase"] == "load"]
V0 = 4 / 3 * math.pi * R ** 3
x = [float(r["h_m"]) / R for r in rows]
F = [float(r["F_N"]) for r in rows]
Feq = [2 * math.pi * R ** 2 / 3 * abs(float(r["love_weber_xx_Pa"]) - float(r["love_weber_zz_Pa"]))
       * float(r["volume_m3"]) / V0 for r in rows]
def at(xs, ys, y):  # linear inverse of the increasing table ys(xs)
    for i in range(1, len(ys)):
        if ys[i] >= y:
            return xs[i - 1] + (xs[i] - xs[i - 1]) * (y - ys[i - 1]) / (ys[i] - ys[i - 1])
    raise SystemExit("threshold beyond the table")
m, D_ref = 8.0, 100e-6
F0 = Feq[[i for i in range(len(x)) if x[i] >= 0.15][0]]
k = 2 - 3 / m
rng = random.Random(20151)
truth = os.fdopen(3, "w")  # what was drawn: F_0, then each test's threshold
print("F_0_N,%r" % F0, file=truth)
print("test_id,granule_diameter_m,fracture_force_N,fracture_approach_m")
for i in range(n):
    D = (90e-6, 100e-6, 112e-6)[i % 3]
    w = (-math.log(1 - rng.random())) ** (1 / m)
    target = F0 * (D / D_ref) ** k * w          # threshold of this granule
    xi = at(x, Feq, target * (D_ref / D) ** 2)  # the stand-in is self-similar: F_eq ~ D^2 at equal h/R
    Fi = at(F, Feq, target * (D_ref / D) ** 2) * (D / D_ref) ** 2  # its plate force there
    print("S%d,%r,%r,%r" % (i + 1, D, Fi, xi * D / 2))
    print("S%d,%r" % (i + 1, target), file=truth)
PY
expect 0 "material --fractures: writes the threshold, reports its FE plate runs" \
  "material: fracture: 60 tests, 3 FE plate runs|FE plate runs: 3, 3 started, 0 from the FE cache|Weibull m =" -- \
  "$calibrate" material --tests "$tests" --fractures fractures_synthetic.csv --set fem.executable="$fake" \
  --set fit.max_iterations=3 --out frac
expect 0 "material --fractures: fracture.toml and fracture_criterion.csv" "" -- \
  bash -c "[ -s frac/fracture.toml ] && [ -s frac/fracture_criterion.csv ] && [ -s frac/material.toml ]"
expect 0 "material --fractures: the fitted material is j2's (same fit, deterministic)" "" -- \
  bash -c "diff <(grep -v '^#' j2/material.toml) <(grep -v '^#' frac/material.toml)"
expect 0 "material --fractures: m and F_0 of the drawn law recovered within 3 SE, F_eq as drawn" "recovered" -- \
  /usr/bin/python3 - frac "$n_fractures" fractures_truth.csv <<'PY'
import csv, math, sys, tomllib
run, n = sys.argv[1], int(sys.argv[2])
f = tomllib.load(open(run + "/fracture.toml", "rb"))["fracture"]
truth = open(sys.argv[3]).read().split()
F0_true, drawn = float(truth[0].split(",")[1]), dict(l.split(",") for l in truth[1:])
m_true = 8.0
rows = list(csv.DictReader(open(run + "/fracture_criterion.csv")))
assert len(rows) == n, len(rows)
# The tool's criterion value at each test's approach is the threshold drawn for it
# (per-diameter FE runs, interpolation, criterion: the stand-in's table is fine, 401 rows).
worst = max(abs(float(r["equivalent_force_N"]) / float(drawn[r["test_id"]]) - 1) for r in rows)
print("F_eq,FE vs the drawn thresholds: worst %.2e relative" % worst)
assert worst < 2e-3, "F_eq"
worst_F = max(abs(float(r["fe_force_N"]) / float(r["fracture_force_N"]) - 1) for r in rows)
print("FE plate force vs the tests' forces: worst %.2e relative" % worst_F)
assert worst_F < 2e-3, "F_FE"
k, D_ref = f["size_exponent"], f["reference_diameter_m"]
for r in rows:
    want = float(r["equivalent_force_N"]) * (D_ref / float(r["granule_diameter_m"])) ** k
    assert abs(float(r["equivalent_force_at_reference_N"]) / want - 1) < 1e-9, r
se_m = math.sqrt(6) / math.pi * m_true / math.sqrt(n)
se_lnF0 = 1.053 / (m_true * math.sqrt(n))
m, F0 = f["weibull_modulus"], f["scale_N"]
print("m = %.4g +- %.3g (tool), asymptotic SE %.3g: %.2f SE from %g" % (m, f["weibull_modulus_standard_error"], se_m,
      (m - m_true) / se_m, m_true))
print("k = %.4g (2 - 3/m = %.4g), D_ref = %g, F_0 = %.6g N +- %.2g" % (k, 2 - 3 / m, D_ref, F0,
      f["scale_standard_error_N"]))
print("F_0: %.2f SE from the drawn %.6g N (at D_ref = 100 um; the fit's D_ref by k)" % (
      (math.log(F0) - math.log(F0_true * (D_ref / 100e-6) ** k)) / se_lnF0, F0_true))
assert abs(m - m_true) < 3 * se_m, "m"
assert abs(math.log(F0 / (F0_true * (D_ref / 100e-6) ** k))) < 3 * se_lnF0, "F_0"
assert abs(k - (2 - 3 / m)) < 1e-12 and f["volume_scaling"] is True
assert 0.6 < f["weibull_modulus_standard_error"] / se_m < 1.6, "SE of m"
assert 0.6 < f["scale_standard_error_N"] / (F0 * se_lnF0) < 1.6, "SE of F_0"
assert abs(D_ref / math.exp(sum(math.log(float(r["granule_diameter_m"])) for r in rows) / n) - 1) < 1e-12
print("recovered")
PY
if [[ $have_matplotlib -eq 1 ]]; then
  expect 0 "material --fractures: draws weibull.png (a PNG)" "" -- bash -c "[ \"\$(head -c 4 frac/weibull.png | tail -c 3)\" = PNG ]"
else
  expect 0 "material --fractures: without matplotlib it warns and goes on" "no PNG plots" -- \
    "$calibrate" material --tests "$tests" --fractures fractures_synthetic.csv --set fem.executable="$fake" \
    --set fit.max_iterations=3 --out frac_nompl
fi

# -- all --fractures: the material step evaluates the fractures, the law step
# takes its FE plate runs from the shared cache (none started again) and
# stores the same threshold in contact_law.h5 /fracture.
expect 0 "all --fractures: material runs the 3 FE plate runs, law starts none of them" \
  "material: fracture: FE plate runs: 3, 3 started, 0 from the FE cache|law: fracture: FE plate runs: 3, 0 started, 3 from the FE cache" -- \
  bash -c '"$@" > all_frac.log 2>&1; rc=$?; cat all_frac.log; exit $rc' all \
  "$calibrate" all --tests "$tests" --fractures fractures_synthetic.csv --set fem.executable="$fake" \
  --set fit.max_iterations=3 --set runs.count=3 --set runs.holdout=false --out all_frac
expect 0 "all --fractures: law and material evaluate the same criterion values" "" -- \
  cmp all_frac/material/fracture_criterion.csv all_frac/law/fracture_criterion.csv
expect 0 "all --fractures: the same Weibull fit in both steps" "" -- bash -c \
  "a=\$(sed -n 's/^material: fracture (.*Weibull //p' all_frac.log); b=\$(sed -n 's/^law: fracture (.*Weibull //p' all_frac.log); [ -n \"\$a\" ] && [ \"\$a\" = \"\$b\" ]"
finish
