#include "calibrate/cli/law_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "calibrate/cli/fem_options.h"
#include "calibrate/cli/material_command.h"
#include "calibrate/cli/plot_script.h"
#include "calibrate/fem_runner.h"
#include "calibrate/fracture_fit.h"
#include "calibrate/law/bond_fit.h"
#include "calibrate/law/granule_strength.h"
#include "calibrate/law/law_fit.h"
#include "calibrate/material/plate_tests.h"
#include "calibrate/law_check.h"
#include "common/cli.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/law_file.h"
#include "common/sha256.h"
#include "common/version.h"
#include "dem/stages/fracture.h"
#include "fem/case.h"

namespace greenbody::calibrate {

using config::Range;

void add_law_tables(config::Schema& s) {
  s.table("inputs", "What the law is fitted to")
      .string("material", "", "material.toml of `greenbody-calibrate material` (an fem [material] table); also --material")
      .string("pulloff", "",
              "optional CSV pair_id,granule_diameter_m,h_max_m,pull_off_force_N: identifies the bond strength; "
              "also --pulloff")
      .string("fractures", "",
              "optional CSV test_id,granule_diameter_m,fracture_force_N,fracture_approach_m: the Weibull fracture "
              "threshold; also --fractures");
  s.table("pair", "The FE granule pair (rate-independent plasticity is self-similar: the tables serve any size)")
      .real("radius_m", 50e-6, "m", "granule radius R of the FE runs", Range::above(0));
  s.table("runs", "The FE pair runs: load to h_max, unload to zero force, on a log grid of h_max/R")
      .real("h_max_over_R_min", 0.01, "", "shallowest run (rounded to a table node)", Range{0.0, 0.6, true, false})
      .real("h_max_over_R_max", 0.5, "", "deepest run (exactly)", Range{0.0, 0.6, true, false})
      .integer("count", 8, "number of runs", Range::between(1, 200))
      .integer("load_steps", 20, "load (and unload) steps of each run (fem loading.load_steps)",
               Range::between(2, 100000))
      .boolean("holdout", true, "also run held-out FE pair runs, not used in the fit, that `check` checks the law "
               "against between the fitted runs (stored in /fe_runs with role = \"held_out\")")
      .real_list("holdout_h_max_over_R", {}, "", "h_max/R of the held-out runs, strictly inside the fitted grid and "
                 "off its runs (empty: the geometric midpoint between each two neighbouring fitted runs)",
                 Range{0.0, 0.6, true, false});
  s.table("tables", "The tables of contact_law.h5")
      .real("h_over_R_min", 1e-5, "", "first node at or below (Hertz below the first FE load step)", Range::above(0))
      .integer("points_per_decade", 40, "nodes per decade of h/R (the FE runs sit on nodes)", Range::between(1, 4000));
  s.table("bond", "The FE cohesive bond (fem [bond]; Olsson & Larsson 2015 sec. 4): with a strength the pair runs are "
                  "bonded (load, unload, tension to separation) and the law's bond follows them; --pulloff identifies "
                  "strength_Pa (and energy_J_per_m2 when the tests resolve it) by inverse FE, starting here")
      .real("strength_Pa", 0.0, "Pa",
            "FE bond strength sigma_b (0: no bond; with --pulloff the start of the fit, 0: the closed form "
            "F_b = sigma_b pi a_max^2 on the contact radius of an FE loading run)", Range::at_least(0))
      .real("energy_J_per_m2", 0.0, "J/m^2",
            "FE separation energy per bonded area G_b (fem bond.separation_energy_J_m2; > 0 with a bond)",
            Range::at_least(0))
      .integer("tension_steps", 40, "fem bond.tension_steps of the bonded runs", Range::between(1, 100000))
      .integer("fit_tension_steps", 20,
               "fem bond.tension_steps of the inverse-FE pull-off runs of --pulloff (coarse mesh: 20 instead of 40 "
               "moves their pull-off by <= 0.34 %, far below the tests' scatter, for 8-13 % less CPU per run; their "
               "load steps stay runs.load_steps: 20 of them move it by up to 6 %, bench/calibrate/README.md)",
               Range::between(1, 100000))
      .real("tangential_strength_Pa", -1.0, "Pa",
            "tangential bond strength tau_b: F_tb = tau_b pi a_max^2 (negative: equal to sigma_b)");
  add_fracture_table(s);  // shared with material (calibrate/fracture_fit.h)
  s.table("tolerance", "Largest acceptable residual per branch (stored in /fit/tolerance; `law` and `check` apply "
                       "the built-in limits, the default values here, or a value here where it is tighter: a looser "
                       "one is recorded but not applied; loosen with `check --tolerance`)");
  for (const auto& b : check_branch_table()) s.real(b.name, b.builtin_tolerance, "", b.residual, Range::above(0));
}

config::Schema law_schema() {
  config::Schema s("greenbody-calibrate law");
  add_law_tables(s);
  add_fem_table(s);
  return s;
}

config::Schema all_schema() {
  config::Schema s("greenbody-calibrate all");
  add_material_tables(s);
  add_law_tables(s);
  add_fem_table(s);
  return s;
}

namespace {

std::string fixed(double x, const char* f = "%.4f") {
  char b[32];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

// The held-out runs' h_max/R: runs.holdout_h_max_over_R, or the geometric
// midpoints of the fitted grid (as far from both neighbours as the log grid
// allows: the worst place for the law's interpolation across h_max).
std::vector<double> holdout_grid(const config::Case& c, const std::vector<double>& grid) {
  std::vector<double> x = c.real_list("runs.holdout_h_max_over_R");
  if (x.empty())
    for (std::size_t j = 0; j + 1 < grid.size(); ++j) x.push_back(std::sqrt(grid[j] * grid[j + 1]));
  std::sort(x.begin(), x.end());
  for (double v : x) {
    const bool on_a_run =
        std::any_of(grid.begin(), grid.end(), [&](double g) { return std::abs(v / g - 1) < 1e-9; });
    if (!(v > grid.front() && v < grid.back()) || on_a_run)
      throw io::InputError(case_key_message(
          c, "runs.holdout_h_max_over_R",
          format_real(v) + " must lie strictly between the fitted runs' h_max/R = " + format_real(grid.front()) +
              " and " + format_real(grid.back()) + " and on none of them (a held-out run checks the law between "
              "the fitted runs)"));
  }
  return x;
}

void add_parameter(io::FittedParameters& p, const std::string& name, const std::string& unit, double value, double se) {
  p.names.push_back(name);
  p.units.push_back(unit);
  p.values.push_back(value);
  p.standard_errors.push_back(se);
}

// Block-diagonal covariance of independent fits: variances on the diagonal,
// the given off-diagonal pairs. Infinite variances (not identifiable) keep 0
// covariance and stand as +inf only in standard_errors (the file takes no inf there).
void fill_covariance(io::FittedParameters& p, const std::vector<std::tuple<std::size_t, std::size_t, double>>& pairs) {
  const std::size_t n = p.names.size();
  p.covariance.assign(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(p.standard_errors[i])) p.covariance[i * n + i] = p.standard_errors[i] * p.standard_errors[i];
  for (const auto& [i, j, c] : pairs)
    if (std::isfinite(c) && std::isfinite(p.standard_errors[i]) && std::isfinite(p.standard_errors[j]))
      p.covariance[i * n + j] = p.covariance[j * n + i] = c;
}

// Every parameter of the material's model must be given in material.toml:
// config::load fills fem's defaults for the rest (nu 0.3, sigma_y0 5 MPa,
// ...), and a law fitted to those would pass for the user's granule. The keys
// are those fem reads for the model and hardening law (fem/case.cpp rejects
// the others as inapplicable).
void require_complete_material(const config::Case& m, const std::filesystem::path& file) {
  const std::string& model = m.string("material.model");
  std::vector<std::string> keys = {"model", "youngs_modulus_Pa", "poisson_ratio"};
  if (model != "elastic") {
    const std::string& hardening = m.string("material.hardening");
    keys.push_back("hardening");
    if (hardening != "table") keys.push_back("yield_stress_Pa");  // a table starts at its own sigma_y0
    if (hardening == "linear") keys.push_back("hardening_modulus_Pa");
    else if (hardening == "power") keys.insert(keys.end(), {"hardening_eps0", "hardening_exponent"});
    else keys.insert(keys.end(), {"hardening_table_eps_p", "hardening_table_sigma_Pa"});
  }
  if (model == "deshpande_fleck") keys.insert(keys.end(), {"yield_surface_alpha", "initial_relative_density"});
  std::string missing;
  for (const auto& k : keys)
    if (!m.was_set("material." + k)) missing += (missing.empty() ? "'" : ", '") + k + "'";
  if (!missing.empty()) {
    const auto choice = [&](const char* key) {
      const std::string dotted = std::string("material.") + key;
      return std::string(key) + " = \"" + m.string(dotted) + "\"" + (m.was_set(dotted) ? "" : " by default");
    };
    throw io::InputError(file.string() + ": [material] does not give " + missing + " (" + choice("model") +
                         (model == "elastic" ? "" : ", " + choice("hardening")) +
                         "): every parameter of the model must be written in the file, or fem's defaults would stand "
                         "in for the granule's material; write it, or re-run `greenbody-calibrate material`");
  }
}
}  // namespace

int run_law(const config::Case& c, const io::OutputDir& out, const std::string& command, const std::string& self) {
  const auto t0 = std::chrono::steady_clock::now();
  // ---------------------------------------------------------------- inputs, all read before any FE run
  if (c.string("inputs.material").empty())
    throw io::InputError(case_key_message(c, "inputs.material", "is empty: give the material with --material "
                                                                   "material.toml (from `greenbody-calibrate material`)"));
  const auto material_file = config::resolve_relative_to(c.source(), c.string("inputs.material"));
  const config::Case material = config::load(fem::case_schema(), material_file);
  require_complete_material(material, material_file);
  // (fem's own cross-key checks run in every FE run, which reports them with the key)
  const double E = material.real("material.youngs_modulus_Pa"), nu = material.real("material.poisson_ratio");
  const double sigma_y = material.real("material.yield_stress_Pa");
  std::string source_identity = io::sha256_of_file(material_file);

  std::vector<PullOffTest> pulloff;
  std::filesystem::path pulloff_file;
  if (!c.string("inputs.pulloff").empty()) {
    pulloff_file = config::resolve_relative_to(c.source(), c.string("inputs.pulloff"));
    pulloff = read_pull_off_tests(pulloff_file);
    source_identity += io::sha256_of_file(pulloff_file);
  }
  // The fracture tests, checked (columns, numbers, the approach the FE plate run reaches) before any FE run.
  const FractureInputs fracture_inputs = read_fracture_inputs(c);
  const std::vector<FractureTest>& fractures = fracture_inputs.tests;
  const std::filesystem::path& fractures_file = fracture_inputs.file;
  if (!fractures.empty()) source_identity += io::sha256_of_file(fractures_file);
  const double R = c.real("pair.radius_m");
  const int ppd = static_cast<int>(c.integer("tables.points_per_decade"));
  const double x_lo = c.real("runs.h_max_over_R_min"), x_hi = c.real("runs.h_max_over_R_max");
  if (!(x_lo <= x_hi))
    throw io::InputError(case_key_message(c, "runs.h_max_over_R_min", fixed(x_lo, "%g") +
                                                 " must not exceed runs.h_max_over_R_max = " + fixed(x_hi, "%g")));
  if (!(c.real("tables.h_over_R_min") < x_lo))
    throw io::InputError(case_key_message(c, "tables.h_over_R_min", "must lie below runs.h_max_over_R_min"));
  const std::vector<double> grid = law_run_grid(x_lo, x_hi, static_cast<int>(c.integer("runs.count")), ppd);
  const std::vector<double> holdout =
      c.boolean("runs.holdout") ? holdout_grid(c, grid) : std::vector<double>{};

  BondParameters fe_bond{c.real("bond.strength_Pa"), c.real("bond.energy_J_per_m2")};
  const int tension_steps = static_cast<int>(c.integer("bond.tension_steps"));
  if ((fe_bond.strength_Pa > 0 || !pulloff.empty()) && !(fe_bond.energy_J_per_m2 > 0))
    throw io::InputError(case_key_message(c, "bond.energy_J_per_m2",
                                          "must be > 0 with a bond (bond.strength_Pa > 0 or --pulloff): fem's "
                                          "cohesive law needs the separation energy G_b"));

  // ---------------------------------------------------------------- FE pair runs
  FemRunnerOptions runner_options = fem_runner_options(c, out.path_of("fe_runs"), self);
  runner_options.progress = true;
  FemRunner runner(runner_options);
  const std::vector<std::string> material_sets = material_overrides(material);
  std::vector<std::string> pair_base = material_sets;
  pair_base.push_back("loading.load_steps=" + std::to_string(c.integer("runs.load_steps")));

  // The FE bond first (the grid runs are bonded with it): inverse FE of the
  // pull-off tests, each bonded pair at its own diameter and h_max.
  out.write_effective_case(c, command);
  FeBondFit bond_fit;
  if (!pulloff.empty()) {
    FeBondFitOptions bond_options;
    bond_options.start = {fe_bond.strength_Pa, fe_bond.energy_J_per_m2};
    if (!(fe_bond.strength_Pa > 0)) {
      // No start given: the closed form sigma_b = F/(pi a_max^2) on the FE
      // contact radius of one unbonded loading run to the deepest test.
      double x_deepest = 0;
      for (const auto& t : pulloff) x_deepest = std::max(x_deepest, t.h_max / (t.diameter / 2));
      std::vector<std::string> job = pair_base;
      job.insert(job.end(), {"contact.kind=granule_pair", "contact.friction=0", "geometry.radius_m=" + format_real(R),
                             "loading.h_max_over_R=" + format_real(x_deepest), "loading.unload=false"});
      const auto dir = runner.run({job}).front();
      const BondStrengthFit start = closed_form_bond_start(
          pulloff, read_fe_run((dir / "curve.csv").string(), R, x_deepest, dir.filename().string()));
      bond_options.start.strength_Pa = start.strength;
      std::printf("law: bond: closed-form start sigma_b = F/(pi a_max^2) = %.4g +- %.2g Pa (FE loading contact "
                  "radius; RMS %.3g relative)\n", start.strength, start.strength_se, start.rms_relative);
    }
    std::printf("law: bond: inverse FE of %zu pull-off tests (bonded pair runs), start sigma_b = %.4g Pa, G_b = %.4g J/m^2\n",
                pulloff.size(), bond_options.start.strength_Pa, bond_options.start.energy_J_per_m2);
    std::fflush(stdout);
    // The pull-off runs with fewer tension steps than the law grid's (bond.fit_tension_steps).
    bond_fit = identify_fe_bond(
        pulloff, fem_pull_off_model(runner, pulloff, pair_base, static_cast<int>(c.integer("bond.fit_tension_steps"))),
        bond_options);
    fe_bond = {bond_fit.strength_Pa, bond_fit.energy_J_per_m2};
    std::printf("law: bond: sigma_b = %.4g +- %.2g Pa, G_b = %.4g J/m^2 (%s); pull-off tests vs FE: RMS %.3g relative\n",
                bond_fit.strength_Pa, bond_fit.strength_se, bond_fit.energy_J_per_m2, bond_fit.energy_note.c_str(),
                bond_fit.rms_relative);
    for (std::size_t t = 0; t < pulloff.size(); ++t)
      std::printf("law: bond:   %-8s D = %.4g m, h_max = %.4g m: test %.4e N, FE %.4e N (%+.2f %%)\n",
                  pulloff[t].id.c_str(), pulloff[t].diameter, pulloff[t].h_max, pulloff[t].force, bond_fit.predicted[t],
                  100 * (bond_fit.predicted[t] / pulloff[t].force - 1));
  }
  const bool bonded = fe_bond.strength_Pa > 0;

  // The fitted grid runs, then the held-out runs (same settings, other h_max).
  const auto pair_job = [&](double x) {
    std::vector<std::string> job = pair_base;
    job.insert(job.end(), {"contact.kind=granule_pair", "contact.friction=0", "geometry.radius_m=" + format_real(R),
                           "loading.h_max_over_R=" + format_real(x), "loading.unload=true"});
    const auto bond_sets = fem_bond_overrides(fe_bond, tension_steps);
    job.insert(job.end(), bond_sets.begin(), bond_sets.end());
    return job;
  };
  std::vector<std::vector<std::string>> jobs;
  for (double x : grid) jobs.push_back(pair_job(x));
  for (double x : holdout) jobs.push_back(pair_job(x));
  std::printf("law: material E = %.4g Pa, nu = %.3g, sigma_y0 = %.4g Pa from %s; %zu FE pair runs%s, h_max/R = %.4g .. %.4g, "
              "%zu held out\n",
              E, nu, sigma_y, material_file.c_str(), grid.size(), bonded ? " (bonded)" : "", grid.front(), grid.back(),
              holdout.size());
  std::fflush(stdout);
  const auto dirs = runner.run(jobs);

  std::vector<io::FeRun> runs;
  std::vector<UnloadingFit> fits;
  for (std::size_t j = 0; j < grid.size(); ++j)
    runs.push_back(read_fe_run((dirs[j] / "curve.csv").string(), R, grid[j], dirs[j].filename().string()));
  // The radius exponent against the law's a_L(h_max), which needs every fitted run (law_fit.h).
  for (std::size_t j = 0; j < grid.size(); ++j) {
    fits.push_back(fit_unloading(runs[j], fe_contact_radius_over_R(runs, grid[j])));
    const auto& f = fits.back();
    std::printf("law: unloading h_max/R = %.4f: h_r/R = %.5f +- %.2g, n = %.4f +- %.2g, m = %.3f +- %.2g%s, "
                "fit RMS %.2e F_max\n",
                f.h_max_over_R, f.residual_approach_over_R, f.residual_approach_se, f.force_exponent,
                f.force_exponent_se, f.radius_exponent, f.radius_exponent_se,
                f.radius_exponent_fitted ? "" : " (no FE contact radius: Hertz 1/2)", f.rms);
  }

  // The held-out runs: read (and checked for an unloading, as the fitted ones), not fitted.
  std::vector<io::FeRun> held_out;
  for (std::size_t j = 0; j < holdout.size(); ++j) {
    const auto& dir = dirs[grid.size() + j];
    held_out.push_back(read_fe_run((dir / "curve.csv").string(), R, holdout[j], dir.filename().string()));
    held_out.back().role = io::fe_run_held_out;
    fit_unloading(held_out.back(), fe_contact_radius_over_R(runs, holdout[j]));
  }

  // ---------------------------------------------------------------- bond
  LawFitOptions options;
  options.reference_stress_Pa = sigma_y;
  options.youngs_modulus_Pa = E;
  options.poisson_ratio = nu;
  options.radius_m = R;
  options.h_over_R_min = c.real("tables.h_over_R_min");
  options.points_per_decade = ppd;
  options.bond_strength_Pa = fe_bond.strength_Pa;
  options.bond_energy_J_per_m2 = fe_bond.energy_J_per_m2;
  for (const auto& t : pulloff) options.h_over_R_end = std::max(options.h_over_R_end, t.h_max / (t.diameter / 2));
  std::string bond_source;
  if (!pulloff.empty())
    bond_source = "FE bond identified by inverse FE of " + pulloff_file.filename().string() +
                  " (bonded granule_pair runs): sigma_b = " + fixed(bond_fit.strength_Pa, "%.4g") + " +- " +
                  fixed(bond_fit.strength_se, "%.2g") + " Pa; G_b = " + fixed(bond_fit.energy_J_per_m2, "%.4g") +
                  " J/m^2: " + bond_fit.energy_note;
  else
    bond_source = "bond parameters from the case file (bond.strength_Pa = " + fixed(options.bond_strength_Pa, "%g") +
                  ", bond.energy_J_per_m2 = " + fixed(options.bond_energy_J_per_m2, "%g") + "): no --pulloff";
  std::printf("law: %s\n", bond_source.c_str());
  // The law's bond per bonded run, through the DEM's law (bond_fit.h).
  if (bonded) {
    for (const LawBondFit& b : fit_law_bond(runs, fits, options)) {
      options.bond_at_runs.push_back(b.bond);
      std::printf("law: bond h_max/R = %.4f: FE pull-off %.4e N, law %.4e N; sigma_eff = %.4g Pa (%.3f sigma_b), "
                  "G_eff = %.4g J/m^2; work FE %.3e J, law %.3e J; tension RMS %.2e F_b\n",
                  b.h_max_over_R, b.fe_pull_off_N, b.law_pull_off_N, b.bond.strength_Pa,
                  b.bond.strength_Pa / fe_bond.strength_Pa, b.bond.energy_J_per_m2, b.fe_work_J, b.law_work_J,
                  b.tension_rms);
    }
    if (options.bond_at_runs.empty())
      throw io::InputError("bonded FE pair runs without a tension branch: fem did not pull any bond (check [bond])");
  }
  options.tangential_bond_strength_Pa =
      c.real("bond.tangential_strength_Pa") < 0 ? options.bond_strength_Pa : c.real("bond.tangential_strength_Pa");

  // ---------------------------------------------------------------- the file
  io::LawFile file;
  file.law_family = "tabulated";
  file.tables = build_law_tables(runs, fits, options);
  file.provenance.tool_version = cli::version_string("greenbody-calibrate law");
  file.provenance.git_revision = git_revision;
  file.provenance.created_utc = io::utc_timestamp();
  file.provenance.source_data_sha256 = io::sha256_hex(source_identity);
  file.provenance.case_sha256 = c.sha256();
  file.provenance.command = command + "  [" + bond_source + "]";

  io::FittedParameters& p = file.parameters;
  std::vector<std::tuple<std::size_t, std::size_t, double>> pairs;
  for (const auto& f : fits) {
    const std::string at = "@h_max/R=" + fixed(f.h_max_over_R);
    pairs.emplace_back(p.names.size(), p.names.size() + 1, f.covariance_hr_n);
    add_parameter(p, "residual_approach_over_R" + at, "1", f.residual_approach_over_R, f.residual_approach_se);
    add_parameter(p, "unloading_force_exponent" + at, "1", f.force_exponent, f.force_exponent_se);
    add_parameter(p, "unloading_radius_exponent" + at, "1", f.radius_exponent, f.radius_exponent_se);
  }
  if (!pulloff.empty()) {
    add_parameter(p, "bond_strength_Pa", "Pa", bond_fit.strength_Pa, bond_fit.strength_se);
    if (bond_fit.energy_fitted) {
      pairs.emplace_back(p.names.size() - 1, p.names.size(),
                         bond_fit.correlation * bond_fit.strength_se * bond_fit.energy_se);
      add_parameter(p, "bond_energy_J_per_m2", "J/m^2", bond_fit.energy_J_per_m2, bond_fit.energy_se);
    }
  }

  if (!fractures.empty()) {
    // The DEM's criterion value at each measured fracture and its Weibull law
    // (calibrate/fracture_fit.h, the same as `material --fractures`): FE plate
    // runs at the material of material.toml, one per granule diameter; after
    // `material --fractures` on the same FE cache (as in `all`) they are its runs, none is started again.
    const FractureThreshold ft = fit_fracture_threshold(
        fractures, runner, fracture_fit_settings(c, fractures, material_sets), "law");
    write_fracture_criterion(out, ft);
    const WeibullFit& w = ft.weibull.fit;
    file.fracture = fracture_model(ft);  // with modulus_identifiable (SE/m <= 0.3)
    pairs.emplace_back(p.names.size(), p.names.size() + 1, w.covariance);
    add_parameter(p, "weibull_modulus", "1", w.modulus, w.modulus_se);
    add_parameter(p, "weibull_scale_N", "N", w.scale, w.scale_se);
  }
  fill_covariance(p, pairs);

  for (std::size_t j = 0; j < runs.size(); ++j) file.fe_runs["pair_h_max_over_R_" + fixed(grid[j])] = runs[j];
  for (std::size_t j = 0; j < held_out.size(); ++j)
    file.fe_runs["holdout_h_max_over_R_" + fixed(holdout[j])] = held_out[j];

  // ---------------------------------------------------------------- residuals through the DEM's law
  const std::vector<std::string>& branches = check_branches();
  file.fit.branches = branches;
  for (const auto& b : branches) file.fit.tolerance.push_back(c.real("tolerance." + b));
  const CheckReport report = check_law(file);
  for (const auto& [name, run] : file.fe_runs) file.fit.runs.push_back(name);
  file.fit.rms.assign(file.fit.runs.size() * branches.size(), 0.0);
  for (const auto& r : report.rows) {
    const std::size_t i = std::find(file.fit.runs.begin(), file.fit.runs.end(), r.run) - file.fit.runs.begin();
    const std::size_t b = std::find(branches.begin(), branches.end(), r.branch) - branches.begin();
    file.fit.rms[i * branches.size() + b] = r.rms;
  }
  bool passed = report.passed();
  if (!pulloff.empty()) {
    // The pull-off tests as one more row: the identified FE bond against them
    // (relative RMS in the pull_off column; test scatter included, not re-checked).
    file.fit.runs.push_back("pull_off_tests");
    file.fit.rms.resize(file.fit.runs.size() * branches.size(), 0.0);
    file.fit.rms.back() = bond_fit.rms_relative;
  }
  io::write_law_file(out.path_of("contact_law.h5"), file);

  // Data and law side by side, for scripts/plot_law_fit.py.
  io::CsvWriter csv(out.path_of("law_fit_curves.csv"),
                    {"run", "role", "h_max_over_R", "h_m", "F_N", "law_F_N", "a_m", "phase"});
  for (const auto& [name, run] : file.fe_runs) {
    const auto F = law_forces(file, run);
    for (std::size_t i = 0; i < run.h_m.size(); ++i)
      csv.row({name, run.role, run.h_max_over_R, run.h_m[i], run.F_N[i], F[i], run.a_m[i], law_branches()[run.phase[i]]});
  }
  csv.commit();
  {  // The law's h_max-indexed columns over the runs' range (h_r, a at h_max).
    io::CsvWriter t(out.path_of("law_fit_tables.csv"),
                    {"h_max_over_R", "residual_approach_over_R", "contact_radius_over_R", "pull_off_force_N"});
    const auto& tb = file.tables;
    const double F_scale = tb.reference_stress_Pa * tb.reference_radius_m * tb.reference_radius_m;
    for (std::size_t i = 0; i < tb.h_over_R.size(); ++i)
      if (tb.h_over_R[i] >= 0.5 * grid.front() && tb.h_over_R[i] <= 1.5 * grid.back())
        t.row({tb.h_over_R[i], tb.residual_approach[i], tb.loading_contact_radius[i], tb.pull_off_force[i] * F_scale});
    t.commit();
  }
  // PNGs of the fit (a convenience: the numbers are the product).
  run_plot_script(self, "plot_law_fit.py", out.dir());

  std::printf("%s", report.table().c_str());
  // The exit code follows what `check` re-verifies (the law against the FE
  // curves, pull-off included); the tests against the FE bond mix their scatter
  // with the FE's misfit, so that is reported, not a pass/fail.
  if (!pulloff.empty())
    std::printf("pull-off tests vs the identified FE bond: RMS %.3e relative (%zu tests)\n", bond_fit.rms_relative,
                pulloff.size());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("law: %s -> %s (%zu fitted + %zu held-out FE runs, %d started, %d cached, %.1f s)\n",
              passed ? "fit within tolerance" : "WARNING: a residual exceeds its tolerance",
              out.path_of("contact_law.h5").c_str(), runs.size(), held_out.size(), runner.processes_started(),
              runner.cache_hits(), seconds);
  return passed ? 0 : 1;
}

// ---------------------------------------------------------------- all
namespace {
// A step is skipped when its output exists beside a stamp of the inputs that
// made it: the input files' contents and the case keys of the step's tables,
// except those that do not change a result (which solver binary, how many
// processes, where the cache is).
std::string stamp_of(const std::vector<std::filesystem::path>& files, const config::Case& c,
                     const std::vector<std::string>& tables) {
  std::string identity;
  for (const auto& t : tables)
    for (const config::KeySpec& k : c.schema().find_table(t)->keys) {
      const std::string dotted = t + "." + k.name;
      if (dotted == "fem.executable" || dotted == "fem.jobs" || dotted == "fem.cache") continue;
      if (dotted == "tests.plate_tests" || dotted.rfind("inputs.", 0) == 0) continue;  // files: by content below
      identity += dotted + "=" + toml_value(c, k, dotted) + "\n";
    }
  for (const auto& f : files) identity += (f.empty() ? std::string("-") : io::sha256_of_file(f)) + "\n";
  return io::sha256_hex(identity);
}

bool up_to_date(const io::OutputDir& dir, const char* product, const std::string& stamp) {
  if (!std::filesystem::exists(dir.path_of(product))) return false;
  std::FILE* f = std::fopen(dir.path_of("inputs.sha256").c_str(), "r");
  if (!f) return false;
  char buffer[80] = {0};
  const bool same = std::fgets(buffer, sizeof buffer, f) && stamp == std::string(buffer).substr(0, 64);
  std::fclose(f);
  return same;
}

config::Case with_overrides(const config::Case& c, const std::vector<std::string>& overrides) {
  return config::from_string(c.schema(), c.to_toml(), c.source().empty() ? "" : c.source().string(), overrides);
}
}  // namespace

int run_all(const config::Case& given, const io::OutputDir& out, const std::string& command, const std::string& self) {
  // One FE cache for both steps, so a rerun reuses every finished run.
  std::vector<std::string> shared;
  if (given.string("fem.cache").empty()) shared.push_back("fem.cache=\"" + out.path_of("fe_runs").string() + "\"");
  // The fracture tests are plate tests too: their FE run takes the tests' plate friction.
  if (!given.was_set("fracture.plate_friction"))
    shared.push_back("fracture.plate_friction=" + format_real(given.real("tests.plate_friction")));
  const config::Case c = with_overrides(given, shared);
  if (c.string("tests.plate_tests").empty())
    throw io::InputError(case_key_message(c, "tests.plate_tests", "is empty: give the plate tests with --tests FILE.csv"));

  // Validate every input before the first FE run.
  const auto tests_file = config::resolve_relative_to(c.source(), c.string("tests.plate_tests"));
  read_plate_tests(tests_file);
  const auto pulloff_file = config::resolve_relative_to(c.source(), c.string("inputs.pulloff"));  // "": none
  const auto fractures_file = config::resolve_relative_to(c.source(), c.string("inputs.fractures"));
  if (!pulloff_file.empty()) read_pull_off_tests(pulloff_file);
  if (!fractures_file.empty()) read_fracture_tests(fractures_file);

  const io::OutputDir material_dir(out.path_of("material"));
  // The material step also evaluates the fracture tests (material --fractures): their file and [fracture] count.
  const std::string material_stamp = stamp_of({tests_file, fractures_file}, c, {"tests", "fit", "fracture", "fem"});
  if (up_to_date(material_dir, "material.toml", material_stamp)) {
    std::printf("all: step 1/2 material: up to date (%s), skipped\n", material_dir.path_of("material.toml").c_str());
  } else {
    std::printf("all: step 1/2 material -> %s\n", material_dir.dir().c_str());
    std::fflush(stdout);
    const int rc = run_material(c, material_dir, command, self);
    if (rc != 0) return rc;
    material_dir.write("inputs.sha256", material_stamp + "\n");
  }

  const auto material_toml = material_dir.path_of("material.toml");
  const config::Case law_case = with_overrides(c, {"inputs.material=\"" + std::filesystem::absolute(material_toml).string() + "\""});
  const io::OutputDir law_dir(out.path_of("law"));
  const std::string law_stamp = stamp_of({material_toml, pulloff_file, fractures_file}, law_case,
                                         {"pair", "runs", "tables", "bond", "fracture", "tolerance", "fem"});
  if (up_to_date(law_dir, "contact_law.h5", law_stamp)) {
    std::printf("all: step 2/2 law: up to date (%s), skipped\n", law_dir.path_of("contact_law.h5").c_str());
    return 0;
  }
  std::printf("all: step 2/2 law -> %s\n", law_dir.dir().c_str());
  std::fflush(stdout);
  const int rc = run_law(law_case, law_dir, command, self);
  if (rc == 0) law_dir.write("inputs.sha256", law_stamp + "\n");
  return rc;
}

}  // namespace greenbody::calibrate
