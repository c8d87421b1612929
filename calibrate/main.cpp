// greenbody-calibrate: fits of the granule material and of the contact law,
// and the check CI runs on a law file. A thin shell over greenbody_calibrate.
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "calibrate/cli/material_command.h"
#include "calibrate/law_check.h"
#include "common/cli.h"
#include "common/law_file.h"

int main(int argc, char** argv) {
  using namespace greenbody;
  CLI::App app{"greenbody calibration: identify the granule material from plate tests; check a contact_law.h5 "
               "against its FE runs (the law fit follows)",
               "greenbody-calibrate"};
  app.require_subcommand(1);

  const config::Schema material_schema = calibrate::material_schema();
  cli::CaseOptions material_options;
  std::string tests_file;
  auto* material = app.add_subcommand("material", "Identify the granule material (J2, linear hardening) by Ceres "
                                                  "least squares of FE plate tests against every measured test; "
                                                  "writes material.toml, fit_report.json, fit_curves.csv");
  cli::add_case_options(*material, material_options, material_schema);
  material->add_option("--tests", tests_file, "plate tests CSV (same as --set tests.plate_tests=FILE)");

  std::filesystem::path law_file;
  std::vector<double> tolerance(calibrate::law_branches().size(), NAN);
  auto* check = app.add_subcommand("check", "Re-evaluate the stored law against the stored FE curves; exit 1 when "
                                            "a residual exceeds its tolerance");
  check->add_option("file", law_file, "contact_law.h5")->required();
  for (std::size_t b = 0; b < tolerance.size(); ++b) {
    const auto& name = calibrate::law_branches()[b];
    check->add_option("--tolerance-" + name, tolerance[b],
                      "largest acceptable RMS(F_law - F_FE)/F_max on the " + name + " branch (default: /fit/tolerance)")
        ->check(CLI::PositiveNumber);
  }

  return cli::run_tool(app, argc, argv, [&] {
    if (material->parsed()) {
      if (!tests_file.empty()) material_options.overrides.push_back("tests.plate_tests=\"" + tests_file + "\"");
      const auto c = cli::load_case(material_options, material_schema);
      const auto self = std::filesystem::canonical("/proc/self/exe").string();
      return calibrate::run_material(c, io::OutputDir(material_options.out_dir), cli::command_line(argc, argv), self);
    }
    const io::LawFile file = io::read_law_file(law_file);
    const auto report = calibrate::check_law(file, tolerance);
    std::cout << law_file.string() << ": law '" << file.law_family << "' against its " << file.fe_runs.size()
              << " FE runs\n"
              << report.table();
    std::cout << (report.passed() ? "check passed\n" : "check FAILED: a residual exceeds its tolerance\n");
    return report.passed() ? 0 : 1;
  });
}
