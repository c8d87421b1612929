#include "calibrate/cli/material_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "calibrate/cli/fem_options.h"
#include "calibrate/cli/plot_script.h"
#include "calibrate/fem_runner.h"
#include "calibrate/fracture_fit.h"
#include "calibrate/material/material_fit.h"
#include "common/cli.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/json.h"
#include "common/sha256.h"
#include "fem/case.h"

namespace greenbody::calibrate {

using config::Range;

void add_material_tables(config::Schema& s) {
  s.table("tests", "The measured single-granule plate tests")
      .string("plate_tests", "",
              "CSV test_id,granule_diameter_m,approach_m,force_N (rows in time order, loading then unloading); "
              "relative to this case file; also --tests")
      .real("plate_friction", 0.3, "", "Coulomb friction between granule and plates during the tests",
            Range::at_least(0));
  s.table("fit", "The least-squares identification")
      .string("model", "j2",
              "material model identified: j2 (J2, linear isotropic hardening: E, sigma_y0, H); deshpande_fleck "
              "(porous granule, the same Y with a pressure-dependent yield surface: E, sigma_y0, H, alpha); "
              "compare (fit both, keep the one of lower BIC = 2 cost + k ln n)",
              {"j2", "deshpande_fleck", "compare"})
      .real("initial_relative_density", 0.48, "",
            "relative density D0 of the virgin granule for deshpande_fleck (given, not fitted: the fem model only "
            "reports it; 0.48 is Powder A, DESIGN.md)",
            Range{0.0, 1.0, true, false})
      .real("yield_surface_alpha", 0.0, "",
            "deshpande_fleck: start of alpha (0: the better of 0.5 and 1.5 on the start grid), and its value when "
            "fit_yield_surface_alpha = false",
            Range::between(0.0, 50.0))
      .boolean("fit_yield_surface_alpha", true, "deshpande_fleck: identify alpha (false: keep yield_surface_alpha)")
      .real("poisson_ratio", 0.3, "", "Poisson's ratio, fixed (force-approach data do not determine it)",
            Range{-1.0, 0.5, true, true})
      .boolean("fit_hardening", true, "identify the hardening modulus (false: keep the initial guess)")
      .integer("max_iterations", 20, "Levenberg-Marquardt iterations at most", Range::between(1, 500))
      .real("huber_scale", 3.0, "", "Huber loss threshold in units of the estimated noise", Range::above(0))
      .real("log_step", 0.01, "", "central-difference step in ln(parameter)", Range{1e-6, 0.5, false, false})
      .real("parameter_tolerance", 1e-3, "",
            "converged when no parameter changes by more than this fraction of its value in an accepted "
            "Levenberg-Marquardt step, or in a rejected step's candidate (the steps tried next from the accepted "
            "point are shorter still); the FE curves do not resolve much smaller changes",
            Range::above(0))
      .real("cost_tolerance", 1e-4, "",
            "converged when an accepted step lowers the cost by less than this fraction (1e-4 of a cost near "
            "samples/2 is far below one sigma of the fit)",
            Range::above(0))
      .real("step_tolerance", 0.1, "",
            "converged when the Gauss-Newton step still to go from an accepted point is shorter than this many "
            "standard errors (sqrt(delta^T C^-1 delta)): the next step would not move the result (0: off)",
            Range::at_least(0))
      .boolean("start_grid", true,
               "start Levenberg-Marquardt from the best of the closed-form guess and a 3 x 3 (sigma_y0, H) grid "
               "of FE runs around it (9 more runs)");
}

config::Schema material_schema() {
  config::Schema s("greenbody-calibrate material");
  add_material_tables(s);
  // law and all have these too ([inputs] with more files): one key, one meaning in all three.
  s.table("inputs", "Optional tests evaluated with the identified material")
      .string("fractures", "",
              "optional CSV test_id,granule_diameter_m,fracture_force_N,fracture_approach_m: the Weibull fracture "
              "threshold (fracture.toml, weibull.png); also --fractures");
  add_fracture_table(s);
  add_fem_table(s);
  return s;
}

std::string toml_value(const config::Case& c, const config::KeySpec& k, const std::string& dotted) {
  std::string v;
  switch (k.kind) {
    case config::Kind::real: return format_real(c.real(dotted));
    case config::Kind::integer: return std::to_string(c.integer(dotted));
    case config::Kind::boolean: return c.boolean(dotted) ? "true" : "false";
    case config::Kind::string: return "\"" + c.string(dotted) + "\"";
    case config::Kind::real_list:
      v = "[";
      for (double x : c.real_list(dotted)) v += (v.size() > 1 ? "," : "") + format_real(x);
      return v + "]";
    case config::Kind::string_list:
      v = "[";
      for (const auto& x : c.string_list(dotted)) v += (v.size() > 1 ? ",\"" : "\"") + x + "\"";
      return v + "]";
  }
  return v;
}

std::vector<std::string> material_overrides(const config::Case& m) {
  std::vector<std::string> o;
  for (const config::KeySpec& k : m.schema().find_table("material")->keys) {
    const std::string dotted = "material." + k.name;
    if (m.was_set(dotted)) o.push_back(dotted + "=" + toml_value(m, k, dotted));
  }
  return o;
}

namespace {
std::string material_toml(const MaterialFitResult& fit, const std::string& provenance, const std::string& comparison) {
  const auto& m = fit.material;
  char buf[4096];
  std::string stats;
  for (const auto& p : fit.parameters) {
    std::snprintf(buf, sizeof buf, "#   %-22s %.6g +- %.3g (initial %.6g)%s\n", p.name.c_str(), p.value, p.standard_error,
                  p.initial, !p.fitted ? " held fixed" : (p.identifiable ? "" : " NOT IDENTIFIABLE"));
    stats += buf;
  }
  for (const auto& r : fit.residuals) {
    std::snprintf(buf, sizeof buf, "#   test %-10s RMS %.3g F_max, %.3g noise sigmas\n", r.id.c_str(), r.rms_relative,
                  r.rms_scaled);
    stats += buf;
  }
  std::string table = "[material]\nmodel = \"" + std::string(model_name(fit.model)) +
                      "\"\nyoungs_modulus_Pa = " + io::json_number(m.youngs_modulus) +
                      "\npoisson_ratio = " + io::json_number(m.poisson_ratio) +
                      "\nyield_stress_Pa = " + io::json_number(m.yield_stress) +
                      "\nhardening = \"linear\"\nhardening_modulus_Pa = " + io::json_number(m.hardening_modulus) + "\n";
  if (fit.model == MaterialModel::deshpande_fleck)
    table += "yield_surface_alpha = " + io::json_number(m.yield_surface_alpha) +
             "\ninitial_relative_density = " + io::json_number(m.initial_relative_density) + "\n";
  return "# The granule material identified by greenbody-calibrate material: the [material]\n"
         "# table of an fem case. " + provenance + "\n" + comparison + "# Fit: " + fit.termination + "\n" + stats +
         (fit.identifiable ? "" : "# NOT IDENTIFIABLE: " + fit.identifiability_note + "\n") + "\n" + table;
}

// The report of one fit: model, parameters with standard errors, correlations,
// per-test residuals, termination.
io::JsonObject fit_json(const MaterialFitResult& fit) {
  io::JsonObject report;
  report.add("model", model_name(fit.model))
      .add("termination", fit.termination)
      .add("iterations", fit.iterations)
      .add("fe_runs", fit.model_runs)
      .add("final_cost", fit.final_cost)
      .add("samples", static_cast<long>(fit.samples))
      .add("free_parameters", fit.free_parameters)
      .add("bic", bayesian_information_criterion(fit))
      .add("identifiable", fit.identifiable);
  if (!fit.identifiable) report.add("identifiability_note", fit.identifiability_note);
  io::JsonObject parameters;
  for (const auto& p : fit.parameters) {
    io::JsonObject q;
    q.add("value", p.value).add("standard_error", p.standard_error).add("initial", p.initial).add("unit", p.unit);
    q.add("fitted", p.fitted).add("identifiable", p.identifiable);
    if (p.fitted && !p.identifiable) q.add("note", "not identifiable");
    parameters.add(p.name, q);
  }
  report.add("parameters", parameters);
  if (fit.model == MaterialModel::deshpande_fleck)
    report.add("initial_relative_density", fit.material.initial_relative_density);
  report.add("correlation", fit.correlation);
  io::JsonObject residuals;
  for (const auto& r : fit.residuals) {
    io::JsonObject q;
    q.add("rms_over_F_max", r.rms_relative).add("rms_over_noise", r.rms_scaled);
    residuals.add(r.id, q);
  }
  report.add("residuals", residuals);
  return report;
}

// Data against the fitted model, sample by sample (for the plot).
void write_fit_curves(const io::OutputDir& out, const std::string& name, const std::vector<PlateTest>& tests,
                      PlateTestModel& model, const PlateMaterial& material) {
  std::vector<PlateRun> runs;
  for (const auto& t : tests) runs.push_back({material, t.diameter, t.h_max()});
  const auto curves = model.run(runs);  // the fit's last point: cached
  io::CsvWriter csv(out.path_of(name),
                    {"test_id", "granule_diameter_m", "approach_m", "force_N", "model_force_N", "noise_N", "phase"});
  for (std::size_t t = 0; t < tests.size(); ++t) {
    const auto F = predicted_forces(tests[t], curves[t]);
    for (std::size_t i = 0; i < F.size(); ++i)
      csv.row({tests[t].id, tests[t].diameter, tests[t].approach[i], tests[t].force[i], F[i], tests[t].noise[i],
               tests[t].loading(i) ? "load" : "unload"});
  }
  csv.commit();
}

MaterialModel parse_model(const std::string& name) {
  return name == "deshpande_fleck" ? MaterialModel::deshpande_fleck : MaterialModel::j2;
}
}  // namespace

int run_material(const config::Case& c, const io::OutputDir& out, const std::string& command, const std::string& self) {
  const std::string& tests_key = c.string("tests.plate_tests");
  if (tests_key.empty())
    throw io::InputError("key 'tests.plate_tests' is empty: give the plate tests with --tests FILE.csv or in the case");
  const auto tests_file = config::resolve_relative_to(c.source(), tests_key);
  const auto tests = read_plate_tests(tests_file);
  // The fracture tests are checked now, before any FE run or output (bad input leaves --out empty).
  const FractureInputs fractures = read_fracture_inputs(c);
  const std::string model_choice = c.string("fit.model");  // j2 | deshpande_fleck | compare (schema-checked)
  if (model_choice != "j2" && !c.boolean("fit.fit_yield_surface_alpha") && !(c.real("fit.yield_surface_alpha") > 0))
    throw io::InputError(case_key_message(c, "fit.yield_surface_alpha",
                                          "must be > 0 when fit.fit_yield_surface_alpha = false (the alpha to keep)"));

  FemRunnerOptions runner_options = fem_runner_options(c, out.path_of("fe_runs"), self);
  runner_options.base_overrides.push_back("contact.friction=" + format_real(c.real("tests.plate_friction")));
  runner_options.progress = true;  // an FE batch (one Jacobian) takes minutes: show each run
  FemRunner runner(runner_options);
  FemPlateModel model(runner);

  MaterialFitOptions options;
  options.model = parse_model(model_choice);
  options.initial_relative_density = c.real("fit.initial_relative_density");
  options.yield_surface_alpha = c.real("fit.yield_surface_alpha");
  options.fit_yield_surface_alpha = c.boolean("fit.fit_yield_surface_alpha");
  options.poisson_ratio = c.real("fit.poisson_ratio");
  options.fit_hardening = c.boolean("fit.fit_hardening");
  options.max_iterations = static_cast<int>(c.integer("fit.max_iterations"));
  options.huber_scale = c.real("fit.huber_scale");
  options.log_step = c.real("fit.log_step");
  options.parameter_tolerance = c.real("fit.parameter_tolerance");
  options.cost_tolerance = c.real("fit.cost_tolerance");
  options.step_tolerance = c.real("fit.step_tolerance");
  options.start_grid = c.boolean("fit.start_grid");

  out.write_effective_case(c, command);
  std::printf("material: %zu plate tests from %s; FE model %s (%s), %d jobs\n", tests.size(), tests_file.c_str(),
              model.name().c_str(), runner_options.executable.c_str(), runner_options.jobs);
  const bool compare = model_choice == "compare";
  ModelComparison comparison;
  if (compare) comparison = compare_models(tests, model, options);
  const MaterialFitResult fit = compare ? comparison.best() : fit_material(tests, model, options);
  std::printf("material: fit stopped: %s\n", fit.termination.c_str());

  write_fit_curves(out, "fit_curves.csv", tests, model, fit.material);
  const std::string tests_sha = io::sha256_of_file(tests_file);
  const auto provenance = [&](io::JsonObject& report) {
    report.add("tool", cli::version_string("greenbody-calibrate material"))
        .add("created_utc", io::utc_timestamp())
        .add("plate_tests", tests_file.string())
        .add("plate_tests_sha256", tests_sha)
        .add("case_sha256", c.sha256())
        .add("fe_model", model.name());
  };
  io::JsonObject report = fit_json(fit);  // the chosen fit, as fit.model = j2 always wrote it
  provenance(report);
  report.add("fit_model", model_choice);
  std::string comparison_note;
  if (compare) {
    // Both fits in full beside the chosen one, and the ranking.
    io::JsonObject table;
    char buf[512];
    for (const MaterialFitResult* f : {&comparison.j2, &comparison.deshpande_fleck}) {
      io::JsonObject one = fit_json(*f);
      provenance(one);
      out.write(std::string("fit_report_") + model_name(f->model) + ".json", one.str());
      write_fit_curves(out, std::string("fit_curves_") + model_name(f->model) + ".csv", tests, model, f->material);
      io::JsonObject row, rms;
      for (const auto& r : f->residuals) rms.add(r.id, r.rms_relative);
      row.add("final_cost", f->final_cost).add("free_parameters", f->free_parameters).add("converged", f->converged)
          .add("bic", bayesian_information_criterion(*f)).add("rms_over_F_max", rms);
      table.add(model_name(f->model), row);
      std::snprintf(buf, sizeof buf, "# compare: %-15s cost %.6g, %d parameters, BIC %.6g\n", model_name(f->model),
                    f->final_cost, f->free_parameters, bayesian_information_criterion(*f));
      comparison_note += buf;
    }
    table.add("criterion", "BIC = 2 cost + k ln n (Schwarz 1978)")
        .add("samples", static_cast<long>(fit.samples))
        .add("better", model_name(comparison.better))
        .add("delta_bic", comparison.bic_j2 - comparison.bic_deshpande_fleck)
        .add("decisive", comparison.decisive());
    report.add("comparison", table);
    comparison_note += std::string("# compare: chosen ") + model_name(comparison.better) +
                       (comparison.decisive() ? " (lower BIC)\n"
                                              : " (lower BIC, NOT decisive: the other fit did not converge; raise "
                                                "fit.max_iterations)\n");
    std::printf("material: compare: %s", comparison_note.c_str());
  }
  report.add("fe_processes_started", runner.processes_started()).add("fe_cache_hits", runner.cache_hits());
  out.write("fit_report.json", report.str());
  out.write("material.toml",
            material_toml(fit,
                          "plate tests " + tests_file.filename().string() + " (sha256 " + tests_sha.substr(0, 12) +
                              "), " + io::utc_timestamp(),
                          comparison_note));
  run_plot_script(self, "plot_material_fit.py", out.dir());  // material_fit.png; warns and goes on without matplotlib

  // The fracture threshold at the fitted material: FE plate runs with the
  // [material] of the material.toml just written, through the overrides `law`
  // makes of it (material_overrides), on a runner without the fit's base
  // friction override — so these runs have the keys `law --fractures` asks the
  // FE cache for, and `all` runs them once.
  if (!fractures.tests.empty()) {
    const config::Case fitted = config::load(fem::case_schema(), out.path_of("material.toml"));
    FemRunnerOptions fracture_options = fem_runner_options(c, out.path_of("fe_runs"), self);
    fracture_options.progress = true;
    FemRunner fracture_runner(fracture_options);
    const FractureThreshold ft = fit_fracture_threshold(
        fractures.tests, fracture_runner, fracture_fit_settings(c, fractures.tests, material_overrides(fitted)),
        "material");
    write_fracture_criterion(out, ft);
    out.write("fracture.toml",
              fracture_toml(ft, "fracture tests " + fractures.file.filename().string() + " (sha256 " +
                                    io::sha256_of_file(fractures.file).substr(0, 12) + "), material.toml (sha256 " +
                                    io::sha256_of_file(out.path_of("material.toml")).substr(0, 12) + "), " +
                                    std::to_string(ft.fe_runs) + " FE plate runs (" + model.name() + ", " +
                                    c.string("fem.refinement") + "), " + io::utc_timestamp()));
    run_plot_script(self, "plot_weibull.py", out.dir());  // weibull.png: probability plot, data vs fit
  }

  // model_runs counts plate tests simulated; tests of one size class share a
  // process (FemPlateModel), and cached runs start none.
  std::printf("material: E = %.4g Pa, sigma_y0 = %.4g Pa, H = %.4g Pa%s (%s, %s) after %d iterations, %d FE runs "
              "(%d started, %d cached) -> %s\n",
              fit.material.youngs_modulus, fit.material.yield_stress, fit.material.hardening_modulus,
              fit.model == MaterialModel::deshpande_fleck
                  ? (", alpha = " + format_real(fit.material.yield_surface_alpha)).c_str() : "",
              model_name(fit.model), fit.identifiable ? "identifiable" : "NOT identifiable", fit.iterations,
              fit.model_runs, runner.processes_started(), runner.cache_hits(), out.path_of("material.toml").c_str());
  return 0;
}

}  // namespace greenbody::calibrate
