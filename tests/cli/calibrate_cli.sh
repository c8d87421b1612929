#!/usr/bin/env bash
# usage: calibrate_cli.sh GREENBODY_CALIBRATE GREENBODY_DEM SCRATCH_DIR SOURCE_DIR [GREENBODY_FEM DOCTOR_LAW_FILE]
# Without GREENBODY_FEM (cli.calibrate): everything through the stand-in FE
# solver tests/calibrate/fake_fem.py. With it (cli.calibrate_fem): `law` on the
# real greenbody-fem, then `check` on its file and on doctored copies.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
cli_setup calibrate dem scratch src fem? doctor? -- "$@"

if [[ -n "$fem" ]]; then
  # The bundled data's true material (granule_tests/README.md) as a material.toml.
  printf '[material]\nmodel = "j2"\nyoungs_modulus_Pa = 1e9\npoisson_ratio = 0.3\nyield_stress_Pa = 5e6\nhardening = "linear"\nhardening_modulus_Pa = 5e7\n' \
    > material.toml
  # Coarse mesh, 4 pair runs on h_max/R = 0.02 .. 0.3 and 3 held-out runs at
  # their geometric midpoints (not fitted): each branch of both within the
  # tolerances of the issue (load 2 %, unload 3 %, h_r 3 % of h_max).
  expect 0 "law on greenbody-fem: 4 coarse pair runs + 3 held out, fit within tolerance" \
    "7 started|3 held out|fit within tolerance" -- \
    "$calibrate" law --material material.toml --set fem.executable="$fem" --set fem.refinement=coarse \
    --set runs.count=4 --set runs.h_max_over_R_min=0.02 --set runs.h_max_over_R_max=0.3 --set runs.load_steps=15 \
    --out law
  expect 0 "law draws its own PNG (FE vs law, h_r and a vs h_max)" "" -- test -s law/law_fit.png
  expect 0 "check passes on the law fitted to greenbody-fem, fitted and held-out rows apart" \
    "check passed|fitted FE runs:|held-out FE runs (not used in the fit):|pair_h_max_over_R_0.3000|holdout_h_max_over_R_|residual_approach" -- \
    "$calibrate" check law/contact_law.h5
  # Doctored copies: one run's branch scaled by 10 %, a fitted run and a
  # held-out one; check must fail on that run and branch only, and name them.
  for role in fit held_out; do
    for branch in load unload; do
      run=$("$doctor" law/contact_law.h5 doctored_${role}_$branch.h5 $branch 1.10 $role) || run="(doctor_law_file failed)"
      expect 1 "check fails on a copy with the $branch branch of $role run $run doctored" "check FAILED|$run" -- \
        "$calibrate" check doctored_${role}_$branch.h5
      "$calibrate" check doctored_${role}_$branch.h5 > check_${role}_$branch.txt 2>&1
      expect 0 "the only failing row is $run / $branch" "" -- bash -c \
        "[ \$(grep -c ' FAIL\$' check_${role}_$branch.txt) -eq 1 ] && grep ' FAIL\$' check_${role}_$branch.txt | grep -qE '^$run +$branch '"
    done
  done
  expect 0 "a looser unload tolerance lets the doctored copies pass" "check passed" -- \
    "$calibrate" check doctored_held_out_unload.h5 --tolerance-unload 0.2
  expect 0 "the same by branch name" "check passed" -- \
    "$calibrate" check doctored_fit_unload.h5 --tolerance unload=0.2

  # The bond (issue 5, --pulloff): pull-off tests made by greenbody-fem itself
  # at a known sigma_b = 1.2 MPa (G_b = 0.2 J/m^2, coarse, the settings of the
  # fit's runs), so the inverse FE must give sigma_b back to its solver
  # tolerance; two tests cannot resolve G_b too, so it stays the case's.
  sigma_true=1.2e6
  printf 'pair_id,granule_diameter_m,h_max_m,pull_off_force_N\n' > pulloff_fem.csv
  for x in 0.1 0.3; do
    "$fem" --set material.model='"j2"' --set material.youngs_modulus_Pa=1e9 --set material.poisson_ratio=0.3 \
      --set material.yield_stress_Pa=5e6 --set material.hardening='"linear"' --set material.hardening_modulus_Pa=5e7 \
      --set geometry.refinement='"coarse"' --set contact.kind='"granule_pair"' --set contact.friction=0 \
      --set geometry.radius_m=5e-5 --set loading.h_max_over_R=$x --set loading.unload=true --set loading.load_steps=10 \
      --set bond.strength_Pa=$sigma_true --set bond.separation_energy_J_m2=0.2 --set bond.tension_steps=20 \
      --out pulloff_fe_$x > pulloff_fe_$x.log 2>&1
    F=$(sed -n 's/.*"pull_off_force_N": *\([-0-9.eE+]*\).*/\1/p' pulloff_fe_$x/summary.json)
    echo "F$x,1e-4,$(awk -v x=$x 'BEGIN{printf "%.17g", x*5e-5}'),$F" >> pulloff_fem.csv
  done
  # Two bonded runs a factor 3 apart on the coarse mesh and a held-out one at
  # their midpoint, h_max/R 0.17: its pull-off within the 5 % (1.9 %; 12 %
  # while the law's a_L followed the FE contact radii that lag behind the
  # contact edge on its plateaus, calibrate/law/law_fit.cpp).
  expect 0 "law --pulloff: inverse FE of greenbody-fem pull-off tests, bonded grid + held-out runs, within tolerance" \
    "inverse FE of 2 pull-off tests|G_b not identifiable|kept from the case|(bonded)|1 held out|fit within tolerance" -- \
    "$calibrate" law --material material.toml --pulloff pulloff_fem.csv --set fem.executable="$fem" \
    --set fem.refinement=coarse --set runs.count=2 --set runs.h_max_over_R_min=0.1 --set runs.h_max_over_R_max=0.3 \
    --set runs.load_steps=10 --set bond.tension_steps=20 --set bond.strength_Pa=1e6 --set bond.energy_J_per_m2=0.2 \
    --set runs.holdout=true --out law_bond
  "$calibrate" law --material material.toml --pulloff pulloff_fem.csv --set fem.executable=/nonexistent \
    --set fem.cache="$scratch/law_bond/fe_runs" --set fem.refinement=coarse --set runs.count=2 \
    --set runs.h_max_over_R_min=0.1 --set runs.h_max_over_R_max=0.3 --set runs.load_steps=10 \
    --set bond.tension_steps=20 --set bond.strength_Pa=1e6 --set bond.energy_J_per_m2=0.2 --set runs.holdout=true \
    --out law_bond2 > law_bond.txt 2>&1
  expect 0 "sigma_b recovered within 0.5 % of the value that made the tests" "" -- bash -c \
    "awk -v t=$sigma_true '/law: bond: sigma_b = /{s=\$5; e=(s/t-1); if(e<0)e=-e; print \"sigma_b\", s, \"rel. error\", e; exit !(e<5e-3)}' law_bond.txt"
  expect 0 "check passes on the bonded law, with a pull_off row per run, the held-out one too" \
    "check passed|pull_off|holdout_h_max_over_R_0.1736" -- \
    "$calibrate" check law_bond/contact_law.h5
  expect 1 "check --tolerance-pull_off tightens the pull-off rows" "check FAILED" -- \
    "$calibrate" check law_bond/contact_law.h5 --tolerance-pull_off 1e-12
  run=$("$doctor" law_bond/contact_law.h5 doctored_pull_off.h5 pull_off 1.10) || run="(doctor_law_file failed)"
  expect 1 "check fails on a copy with the pull-off of $run doctored" "check FAILED|$run" -- \
    "$calibrate" check doctored_pull_off.h5
  "$calibrate" check doctored_pull_off.h5 > check_pull_off.txt 2>&1
  expect 0 "the only failing row is $run / pull_off" "" -- bash -c \
    "[ \$(grep -c ' FAIL\$' check_pull_off.txt) -eq 1 ] && grep ' FAIL\$' check_pull_off.txt | grep -qE '^$run +pull_off '"
  finish
  exit
fi

expect 0 "--help lists the subcommands" "check" -- "$calibrate" --help
expect 0 "--version names tool and revision" "greenbody-calibrate|git" -- "$calibrate" --version
expect 0 "check --help documents the tolerances" "--tolerance-unload" -- "$calibrate" check --help
expect 2 "check: missing file" "missing.h5" -- "$calibrate" check missing.h5
echo "not hdf5" > fake.h5
expect 2 "check: not an HDF5 file" "fake.h5" -- "$calibrate" check fake.h5
"$dem" law-table --out table > /dev/null
expect 2 "check: a sampled preset has no FE runs to check" "no /fe_runs|law-table" -- "$calibrate" check table/contact_law.h5
expect 2 "check: a negative tolerance is refused by the parser" "tolerance" -- \
  "$calibrate" check table/contact_law.h5 --tolerance-load -1
expect 0 "check --help lists a tolerance per branch with the law's defaults" \
  "--tolerance-load|--tolerance-unload|--tolerance-reload|--tolerance-tension|--tolerance-residual_approach|--tolerance-pull_off|writes 0.05|--tolerance" -- \
  "$calibrate" check --help
expect 2 "check: an unknown branch is refused" "tolerance-loading" -- \
  "$calibrate" check table/contact_law.h5 --tolerance-loading 0.1
expect 2 "check: an unknown branch by name is refused, listing the branches" "loading|residual_approach, pull_off" -- \
  "$calibrate" check table/contact_law.h5 --tolerance loading=0.1
expect 2 "check: a tolerance by name must be a number > 0" "'-1' is not a number > 0" -- \
  "$calibrate" check table/contact_law.h5 --tolerance load=-1
# material: documented defaults, a clear error without tests, a run through a stand-in FE solver
expect 0 "material --print-defaults documents every table" "[tests]|[fit]|[fem]|plate_friction" -- \
  "$calibrate" material --print-defaults
"$calibrate" material --print-defaults > defaults_material.toml
expect 2 "material: the defaults need the tests file" "tests.plate_tests|--tests" -- \
  "$calibrate" material defaults_material.toml --out m0
expect 2 "material: a malformed tests file names file and line" "bad.csv:2" -- \
  bash -c "printf 'test_id,granule_diameter_m,approach_m,force_N\nA,-1,0,0\n' > bad.csv && '$calibrate' material --tests bad.csv --out m1"
expect 0 "material: fit through the FE runner" "material: E =" -- "$calibrate" material \
  --tests "$src/examples/powder_A/granule_tests/plate_tests.csv" --set fem.executable="$src/tests/calibrate/fake_fem.py" \
  --set fit.max_iterations=3 --out m2
expect 0 "material: writes material.toml with a [material] table" "[material]|youngs_modulus_Pa" -- cat m2/material.toml
expect 0 "material: writes the fit report" "standard_error|rms_over_F_max" -- cat m2/fit_report.json
expect 0 "material: a rerun reuses the cached FE runs" "material: E =" -- "$calibrate" material \
  --tests "$src/examples/powder_A/granule_tests/plate_tests.csv" --set fem.executable=/nonexistent \
  --set fem.cache="$scratch/m2/fe_runs" --set fit.max_iterations=3 --out m3
# law: the pair runs through the stand-in solver (closed-form elastic-plastic law), then check
fake="$src/tests/calibrate/fake_fem.py"
data="$src/examples/powder_A/granule_tests"
expect 0 "law --print-defaults documents every table" "[inputs]|[runs]|[bond]|[fracture]|[tolerance]" -- \
  "$calibrate" law --print-defaults
expect 2 "law: the defaults need the material" "inputs.material|--material" -- "$calibrate" law --out l0
expect 2 "law: a malformed pull-off file names file and line" "bad_pulloff.csv:2" -- \
  bash -c "printf 'pair_id,granule_diameter_m,h_max_m,pull_off_force_N\nP1,1e-4,x,1\n' > bad_pulloff.csv && \
  '$calibrate' law --material m2/material.toml --pulloff bad_pulloff.csv --set fem.executable='$fake' --out l1"
expect 2 "law: --pulloff needs the separation energy G_b of the FE bond" "bond.energy_J_per_m2|G_b" -- \
  "$calibrate" law --material m2/material.toml --pulloff "$data/pulloff.csv" --set fem.executable="$fake" --out l1
expect 0 "law: fit through the FE runner, with pull-off and fracture tests" \
  "inverse FE of 8 pull-off tests|law: bond: sigma_b|G_b not identifiable|pull_off|Weibull m|fit within tolerance" -- \
  "$calibrate" law --material m2/material.toml --pulloff "$data/pulloff.csv" --fractures "$data/fractures.csv" \
  --set fem.executable="$fake" --set runs.count=4 --set bond.energy_J_per_m2=0.2 --out l2
expect 0 "plot_material_fit.py draws the material fit" "material_fit.png" -- /usr/bin/python3 "$src/scripts/plot_material_fit.py" m2
expect 0 "law draws its own PNG" "" -- test -s l2/law_fit.png
expect 0 "law wrote the held-out runs and the tables the plot needs" "holdout_h_max_over_R|held_out|residual_approach_over_R" -- \
  bash -c "cat l2/law_fit_curves.csv l2/law_fit_tables.csv"
expect 0 "plot_law_fit.py draws the law fit" "law_fit.png" -- /usr/bin/python3 "$src/scripts/plot_law_fit.py" l2
expect 0 "check reports the held-out rows apart" "held-out FE runs (not used in the fit):|holdout_h_max_over_R|check passed" -- \
  "$calibrate" check l2/contact_law.h5
expect 0 "check passes on the fitted law" "check passed|residual_approach" -- "$calibrate" check l2/contact_law.h5
expect 1 "check fails when a tolerance is tightened below the fit" "check FAILED" -- \
  "$calibrate" check l2/contact_law.h5 --tolerance-load 1e-12
expect 1 "check: the residual-approach tolerance can be tightened too" "check FAILED" -- \
  "$calibrate" check l2/contact_law.h5 --tolerance-residual_approach 1e-300
# all: material then law; the second run skips both steps
expect 0 "all: material then law" "step 1/2 material|step 2/2 law|fit within tolerance" -- "$calibrate" all \
  --tests "$data/plate_tests.csv" --pulloff "$data/pulloff.csv" --set fem.executable="$fake" \
  --set fit.max_iterations=3 --set runs.count=3 --set runs.holdout=false --set bond.energy_J_per_m2=0.2 --out a1
expect 0 "all: a rerun with unchanged inputs skips both steps" "material: up to date|law: up to date" -- "$calibrate" all \
  --tests "$data/plate_tests.csv" --pulloff "$data/pulloff.csv" --set fem.executable=/nonexistent \
  --set fit.max_iterations=3 --set runs.count=3 --set runs.holdout=false --set bond.energy_J_per_m2=0.2 --out a1
expect 0 "all: changing a law input reruns only the law, from cached FE runs" "material: up to date|step 2/2 law|0 to run" -- \
  "$calibrate" all --tests "$data/plate_tests.csv" --pulloff "$data/pulloff.csv" --set fem.executable=/nonexistent \
  --set fit.max_iterations=3 --set runs.count=3 --set runs.holdout=false --set bond.energy_J_per_m2=0.2 --set tolerance.pull_off=0.04 --out a1
finish
