#include "calibrate/fracture_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "calibrate/cli/fem_options.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/json.h"
#include "dem/stages/fracture.h"

namespace greenbody::calibrate {

using config::Range;

void add_fracture_table(config::Schema& s) {
  s.table("fracture", "The Weibull threshold of --fractures, in the DEM's criterion: the equivalent plate force "
                      "F_eq = (2 pi R^2/3)(sigma_1 - sigma_3) of the Love-Weber stress of an FE plate run (one per "
                      "granule diameter) at each test's fracture approach")
      .boolean("volume_scaling", true, "F_0 ~ D^(2-3/m): Weibull volume scaling of a strength ~ F/D^2 (Weibull 1951); "
               "false: F_0 ~ D^2 (the same F/D^2 at every size)")
      .real("reference_diameter_m", 0.0, "m", "D_ref of the scale (0: the FE pair's granule diameter 2 pair.radius_m "
            "in law and all; in material, which has no pair, the geometric mean diameter of the fracture tests)",
            Range::at_least(0))
      .real("plate_friction", 0.3, "", "Coulomb friction at the plates of the fracture tests, used in the FE plate "
            "runs (material and all: tests.plate_friction unless set)", Range::at_least(0))
      .integer("load_steps", 40, "load steps of each FE plate run to just past the deepest fracture approach",
               Range::between(2, 100000));
}

FractureInputs read_fracture_inputs(const config::Case& c) {
  FractureInputs in;
  if (!c.schema().find_key("inputs.fractures") || c.string("inputs.fractures").empty()) return in;
  in.file = config::resolve_relative_to(c.source(), c.string("inputs.fractures"));
  in.tests = read_fracture_tests(in.file);
  return in;
}

FractureFitSettings fracture_fit_settings(const config::Case& c, const std::vector<FractureTest>& tests,
                                          std::vector<std::string> material_overrides) {
  FractureFitSettings s;
  s.material_overrides = std::move(material_overrides);
  s.plate_friction = !c.was_set("fracture.plate_friction") && c.schema().find_key("tests.plate_friction")
                         ? c.real("tests.plate_friction")
                         : c.real("fracture.plate_friction");
  s.load_steps = static_cast<int>(c.integer("fracture.load_steps"));
  s.volume_scaling = c.boolean("fracture.volume_scaling");
  s.reference_diameter = c.real("fracture.reference_diameter_m");
  if (!(s.reference_diameter > 0)) {
    if (c.schema().find_key("pair.radius_m")) {
      s.reference_diameter = 2 * c.real("pair.radius_m");
    } else {
      double ln_sum = 0;
      for (const auto& t : tests) ln_sum += std::log(t.diameter);
      s.reference_diameter = tests.empty() ? 0 : std::exp(ln_sum / static_cast<double>(tests.size()));
    }
  }
  return s;
}

namespace {
// The distinct diameters (in file order) and each test's index among them.
struct DiameterGroups {
  std::vector<double> diameter, deepest_h_over_R;
  std::vector<std::size_t> group_of;
};
DiameterGroups diameter_groups(const std::vector<FractureTest>& tests) {
  DiameterGroups g;
  for (const auto& t : tests) {
    const auto it = std::find(g.diameter.begin(), g.diameter.end(), t.diameter);
    const auto k = static_cast<std::size_t>(it - g.diameter.begin());
    if (it == g.diameter.end()) g.diameter.push_back(t.diameter), g.deepest_h_over_R.push_back(0);
    g.deepest_h_over_R[k] = std::max(g.deepest_h_over_R[k], t.approach / (t.diameter / 2));
    g.group_of.push_back(k);
  }
  return g;
}

std::string toml_number(double x) { return std::isfinite(x) ? io::json_number(x) : (x > 0 ? "inf" : "nan"); }
}  // namespace

double FractureThreshold::at_reference(std::size_t i) const {
  return states[i].equivalent_force * std::pow(reference_diameter / tests[i].diameter, weibull.size_exponent());
}

std::vector<std::vector<std::string>> fracture_plate_jobs(const std::vector<FractureTest>& tests,
                                                          const FractureFitSettings& s) {
  const DiameterGroups g = diameter_groups(tests);
  std::vector<std::vector<std::string>> jobs;
  for (std::size_t k = 0; k < g.diameter.size(); ++k) {
    // The granule at its own diameter (no reliance on self-similarity), loaded
    // 2 % past its deepest fracture (read_fracture_tests keeps that below fem's h/R 0.6).
    std::vector<std::string> job = s.material_overrides;
    job.insert(job.end(), {"contact.kind=plate", "contact.friction=" + format_real(s.plate_friction),
                           "geometry.radius_m=" + format_real(g.diameter[k] / 2),
                           "loading.h_max_over_R=" + format_real(fracture_run_margin * g.deepest_h_over_R[k]),
                           "loading.unload=false", "loading.load_steps=" + std::to_string(s.load_steps)});
    jobs.push_back(std::move(job));
  }
  return jobs;
}

FractureThreshold fit_fracture_threshold(const std::vector<FractureTest>& tests, FemRunner& runner,
                                         const FractureFitSettings& s, const std::string& who) {
  FractureThreshold f;
  f.tests = tests;
  f.reference_diameter = s.reference_diameter;
  const DiameterGroups g = diameter_groups(tests);
  const auto jobs = fracture_plate_jobs(tests, s);
  f.fe_runs = static_cast<int>(jobs.size());
  std::printf("%s: fracture: %zu tests, %zu FE plate runs (one per granule diameter) at the identified material, "
              "plate friction %g, %d load steps\n",
              who.c_str(), tests.size(), jobs.size(), s.plate_friction, s.load_steps);
  std::fflush(stdout);
  const int started = runner.processes_started(), cached = runner.cache_hits();
  const auto dirs = runner.run(jobs);
  f.fe_started = runner.processes_started() - started;
  f.fe_cached = runner.cache_hits() - cached;
  std::printf("%s: fracture: FE plate runs: %d, %d started, %d from the FE cache\n", who.c_str(), f.fe_runs,
              f.fe_started, f.fe_cached);

  std::vector<PlateStressHistory> history;
  for (std::size_t k = 0; k < dirs.size(); ++k)
    history.push_back(read_plate_stress_history(dirs[k] / "granule_stress.csv", g.diameter[k] / 2));
  std::vector<double> F_eq, D;
  for (std::size_t i = 0; i < tests.size(); ++i) {
    const FractureTest& t = tests[i];
    const FractureState st = fracture_state(t, history[g.group_of[i]]);
    f.states.push_back(st);
    F_eq.push_back(st.equivalent_force), D.push_back(t.diameter);
    std::printf("%s: fracture %s: D = %.4g m, h/D = %.4f, F = %.4g N (FE %.4g N), F_eq,FE = %.4g N = %.4f F, "
                "sigma1_max = %.4g Pa at r = %.3g m, z = %.3g m, sigma1_max/|sigma_mean,LW| = %.3g\n",
                who.c_str(), t.id.c_str(), t.diameter, t.approach / t.diameter, t.force, st.fe_force,
                st.equivalent_force, st.equivalent_force / t.force, st.sigma1_max, st.sigma1_r, st.sigma1_z,
                st.sigma1_max / std::abs(st.love_weber_mean));
  }
  f.weibull = fit_weibull_forces(F_eq, D, s.reference_diameter, s.volume_scaling);
  const WeibullFit& w = f.weibull.fit;
  std::printf("%s: fracture (%s, F_eq = (2 pi R^2/3)(sigma_1 - sigma_3) of the FE Love-Weber stress): Weibull "
              "m = %.3g +- %.2g, F_0 = %.4g +- %.2g N at D_ref = %.4g m, size exponent k = %.3g, %d tests%s\n",
              who.c_str(), dem::fracture_criterion_name, w.modulus, w.modulus_se, w.scale, w.scale_se,
              s.reference_diameter, f.weibull.size_exponent(), w.samples,
              w.samples < 10 ? " (few tests: m is biased high and uncertain)" : "");
  const double relative_se = modulus_relative_standard_error(w);
  if (relative_se > max_identifiable_modulus_relative_se)
    std::printf("%s: WARNING: fracture: the Weibull modulus is not identifiable from these %d tests: SE/m = %.2f > "
                "%.2f (m = %.3g +- %.2g); stored with /fracture modulus_identifiable = 0, the DEM uses the scale "
                "F_0 but not m unless the crush case sets fracture.weibull_modulus or "
                "fracture.accept_unidentifiable_modulus = true; more fracture tests determine it (SE/m ~ 0.78/sqrt(n))\n",
                who.c_str(), w.samples, relative_se, max_identifiable_modulus_relative_se, w.modulus, w.modulus_se);
  std::fflush(stdout);
  return f;
}

double modulus_relative_standard_error(const WeibullFit& w) {
  if (!(w.modulus > 0) || !std::isfinite(w.modulus_se)) return std::numeric_limits<double>::infinity();
  return w.modulus_se / w.modulus;
}

io::FractureModel fracture_model(const FractureThreshold& f) {
  const WeibullFit& w = f.weibull.fit;
  io::FractureModel m;
  m.criterion = dem::fracture_criterion_name;
  m.weibull_modulus = w.modulus;
  m.scale = w.scale;
  m.scale_units = "N";
  m.reference_diameter_m = f.reference_diameter;
  m.size_exponent = f.weibull.size_exponent();
  m.modulus_relative_standard_error = modulus_relative_standard_error(w);
  m.modulus_identifiable = m.modulus_relative_standard_error <= max_identifiable_modulus_relative_se;
  return m;
}

void write_fracture_criterion(const io::OutputDir& out, const FractureThreshold& f) {
  io::CsvWriter csv(out.path_of("fracture_criterion.csv"),
                    {"test_id", "granule_diameter_m", "fracture_approach_m", "fracture_force_N", "fe_force_N",
                     "equivalent_force_N", "sigma1_max_Pa", "sigma1_r_m", "sigma1_z_m", "love_weber_mean_Pa",
                     "equivalent_force_at_reference_N"});
  for (std::size_t i = 0; i < f.tests.size(); ++i) {
    const FractureTest& t = f.tests[i];
    const FractureState& s = f.states[i];
    csv.row({t.id, t.diameter, t.approach, t.force, s.fe_force, s.equivalent_force, s.sigma1_max, s.sigma1_r,
             s.sigma1_z, s.love_weber_mean, f.at_reference(i)});
  }
  csv.commit();
}

std::string fracture_toml(const FractureThreshold& f, const std::string& source) {
  const WeibullFit& w = f.weibull.fit;
  return "# The granule fracture threshold identified by greenbody-calibrate: Weibull law of the DEM's\n"
         "# criterion F_eq = (2 pi R^2/3)(sigma_1 - sigma_3) of the granule's Love-Weber stress (dem/stages/fracture.h),\n"
         "# evaluated on FE plate runs at the identified material at each measured fracture approach\n"
         "# (fracture_criterion.csv): F_f = F_0 (D/D_ref)^k w, w ~ Weibull(m, 1); maximum likelihood, standard\n"
         "# errors from the observed Fisher information (the MLE of m is biased high for few tests).\n"
         "# `greenbody-calibrate law --fractures` stores the same in contact_law.h5 /fracture, which the DEM\n"
         "# takes (greenbody-dem crush, fracture.from_law_file = true).\n"
         "# " + source + "\n\n"
         "[fracture]\n"
         "criterion = \"" + std::string(dem::fracture_criterion_name) + "\"\n"
         "weibull_modulus = " + toml_number(w.modulus) + "\n"
         "weibull_modulus_standard_error = " + toml_number(w.modulus_se) + "\n"
         "scale_N = " + toml_number(w.scale) + "                # F_0 at D_ref\n"
         "scale_standard_error_N = " + toml_number(w.scale_se) + "\n"
         "covariance_modulus_scale_N = " + toml_number(w.covariance) + "\n"
         "modulus_relative_standard_error = " + toml_number(modulus_relative_standard_error(w)) + "\n"
         "modulus_identifiable = " + (fracture_model(f).modulus_identifiable ? "true" : "false") +
         "        # SE/m <= " + toml_number(max_identifiable_modulus_relative_se) +
         "; false: the DEM takes F_0, not m, unless asked (fracture.accept_unidentifiable_modulus)\n"
         "reference_diameter_m = " + toml_number(f.reference_diameter) + "\n"
         "size_exponent = " + toml_number(f.weibull.size_exponent()) + "           # k = " +
         (w.volume_scaling ? "2 - 3/m (volume scaling)" : "2 (no volume scaling)") + "\n"
         "volume_scaling = " + (w.volume_scaling ? "true" : "false") + "\n"
         "tests = " + std::to_string(w.samples) + "\n"
         "fe_plate_runs = " + std::to_string(f.fe_runs) + "\n";
}

}  // namespace greenbody::calibrate
