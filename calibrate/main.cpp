// greenbody-calibrate: fits of the granule material and of the contact law,
// and the check CI runs on a law file. A thin shell over greenbody_calibrate.
#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <variant>

#include "calibrate/cli/law_command.h"
#include "calibrate/cli/material_command.h"
#include "calibrate/law_check.h"
#include "common/atomic_file.h"
#include "common/cli.h"
#include "common/errors.h"
#include "common/law_file.h"

namespace {
// A path given on the command line is relative to the working directory, also
// when a case file (whose own paths are relative to its folder) is given.
std::string quoted_absolute(const std::string& file) {
  return "\"" + std::filesystem::absolute(file).string() + "\"";
}

// Runs a command into its --out folder. The inputs (CSV, material, case) are
// read inside the command, after the folder was created to prove it writable;
// when they are refused, a folder this run created and left empty is removed
// again, so bad input leaves nothing behind (issue 5, bad input).
template <class Command>
int run_into(const std::filesystem::path& dir, Command&& command) {
  std::error_code ec;
  const bool existed = std::filesystem::exists(dir, ec);
  try {
    return command(greenbody::io::OutputDir(dir));
  } catch (const greenbody::io::InputError&) {
    if (!existed && std::filesystem::is_empty(dir, ec)) std::filesystem::remove(dir, ec);
    throw;
  }
}
}  // namespace

int main(int argc, char** argv) {
  using namespace greenbody;
  // Ceres logs through glog; without this every run starts with
  // "WARNING: Logging before InitGoogleLogging() is written to STDERR".
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_WARNING;

  CLI::App app{"greenbody calibration: identify the granule material from plate tests, fit the contact law to FE "
               "granule-pair runs, check a contact_law.h5 against its FE runs",
               "greenbody-calibrate"};
  app.require_subcommand(1);

  const config::Schema material_schema = calibrate::material_schema();
  cli::CaseOptions material_options;
  std::string tests_file, material_file, pulloff_file, fractures_file;
  auto* material = cli::add_case_command(app, "material", "Identify the granule material (fit.model: J2 with linear "
                                         "hardening, porous Deshpande-Fleck, or compare both by BIC) by Ceres least "
                                         "squares of FE plate tests against every measured test; writes material.toml, "
                                         "fit_report.json, fit_curves.csv, material_fit.png; with --fractures also "
                                         "the Weibull fracture threshold at the fitted material: fracture.toml, "
                                         "fracture_criterion.csv, weibull.png",
                                         material_options, material_schema);
  material->add_option("--case", material_options.case_file, "case file (same as the positional argument)");
  material->add_option("--tests", tests_file, "plate tests CSV (same as --set tests.plate_tests=FILE)");
  material->add_option("--fractures", fractures_file,
                       "fracture tests CSV: the Weibull fracture threshold at the fitted material (inputs.fractures)");

  // law and all: case commands with their own input file (first in --help) and
  // the inputs of the law step.
  const auto add_law_command = [&](const std::string& name, const std::string& description,
                                   cli::CaseOptions& options, const config::Schema& schema,
                                   const std::string& own_flag, std::string& own_file, const std::string& own_help) {
    auto* sub = cli::add_case_command(app, name, description, options, schema);
    sub->add_option(own_flag, own_file, own_help);
    sub->add_option("--case", options.case_file, "case file (same as the positional argument)");
    sub->add_option("--pulloff", pulloff_file, "pull-off tests CSV: identifies the bond strength (inputs.pulloff)");
    sub->add_option("--fractures", fractures_file, "fracture tests CSV: the Weibull fracture threshold (inputs.fractures)");
    return sub;
  };
  const config::Schema law_schema = calibrate::law_schema();
  cli::CaseOptions law_options;
  auto* law = add_law_command("law", "Fit the tabulated contact law to FE granule-pair runs over a grid of h_max/R "
                              "(with the bond strength and the fracture threshold when their tests are given); writes "
                              "contact_law.h5 and law_fit_curves.csv", law_options, law_schema, "--material",
                              material_file, "material.toml of `greenbody-calibrate material` (inputs.material)");

  const config::Schema all_schema = calibrate::all_schema();
  cli::CaseOptions all_options;
  auto* all = add_law_command("all", "material, then law, into OUT/material and OUT/law; resumable (FE runs are "
                              "cached by their inputs in OUT/fe_runs, a finished step with unchanged inputs is "
                              "skipped)", all_options, all_schema, "--tests", tests_file,
                              "plate tests CSV (tests.plate_tests)");

  std::filesystem::path law_file;
  // A tolerance per check branch, --tolerance-<branch> X or --tolerance <branch>=X
  // (default: calibrate::builtin_tolerance, or the file's /fit/tolerance where tighter).
  std::map<std::string, double> tolerance;
  std::vector<std::string> tolerance_pairs;
  auto* check = app.add_subcommand("check", "Re-evaluate the stored law against the stored FE curves (fitted and "
                                            "held-out runs); exit 1 when a residual exceeds its tolerance");
  check->add_option("file", law_file, "contact_law.h5")->required();
  const auto* tolerance_table = law_schema.find_table("tolerance");
  for (const auto& branch : calibrate::check_branches()) {
    double law_default = NAN;
    std::string meaning;
    for (const auto& k : tolerance_table->keys)
      if (k.name == branch) law_default = std::get<double>(k.default_value), meaning = k.doc;
    check->add_option_function<double>("--tolerance-" + branch, [&tolerance, branch](double x) { tolerance[branch] = x; },
                                       "largest acceptable " + meaning + " (default: the built-in limit, which "
                                       "`law` writes " + calibrate::format_tolerance(law_default) + "; the file's "
                                       "/fit/tolerance only where tighter)")
        ->check(CLI::PositiveNumber);
  }
  check->add_option("--tolerance", tolerance_pairs, "BRANCH=X: the same, by branch name (repeatable)")
      ->expected(1)
      ->take_all();  // one value per --tolerance (the file stays positional), all of them kept

  return cli::run_tool(app, argc, argv, [&] {
    const auto self = std::filesystem::canonical("/proc/self/exe").string();
    const auto command = cli::command_line(argc, argv);
    const auto add_inputs = [&](cli::CaseOptions& options) {
      if (!material_file.empty()) options.overrides.push_back("inputs.material=" + quoted_absolute(material_file));
      if (!pulloff_file.empty()) options.overrides.push_back("inputs.pulloff=" + quoted_absolute(pulloff_file));
      if (!fractures_file.empty()) options.overrides.push_back("inputs.fractures=" + quoted_absolute(fractures_file));
      if (!tests_file.empty()) options.overrides.push_back("tests.plate_tests=" + quoted_absolute(tests_file));
    };
    // A case command: the file options (relative to the working directory) as
    // overrides, the case loaded, the run into --out.
    const auto run_case_command = [&](cli::CaseOptions& options, const config::Schema& schema, auto run) {
      add_inputs(options);
      const auto c = cli::load_case(options, schema);
      return run_into(options.out_dir, [&](const io::OutputDir& out) { return run(c, out, command, self); });
    };
    if (material->parsed()) return run_case_command(material_options, material_schema, calibrate::run_material);
    if (law->parsed()) return run_case_command(law_options, law_schema, calibrate::run_law);
    if (all->parsed()) return run_case_command(all_options, all_schema, calibrate::run_all);
    for (const auto& pair : tolerance_pairs) calibrate::parse_tolerance(pair, tolerance);
    const io::LawFile file = io::read_law_file(law_file);
    const auto report = calibrate::check_law(file, tolerance);
    std::cout << law_file.string() << ": law '" << file.law_family << "' against its " << file.fe_runs.size()
              << " FE runs\n"
              << report.table();
    std::cout << (report.passed() ? "check passed\n" : "check FAILED: a residual exceeds its tolerance\n");
    return report.passed() ? 0 : 1;
  });
}
