// greenbody-calibrate: fits of the granule material and of the contact law,
// and the check CI runs on a law file. A thin shell over greenbody_calibrate.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>

#include "calibrate/law_check.h"
#include "common/cli.h"
#include "common/law_file.h"

int main(int argc, char** argv) {
  using namespace greenbody;
  CLI::App app{"greenbody calibration: check a contact_law.h5 against its FE runs "
               "(the material and law fits follow)",
               "greenbody-calibrate"};
  app.require_subcommand(1);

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
    const io::LawFile file = io::read_law_file(law_file);
    const auto report = calibrate::check_law(file, tolerance);
    std::cout << law_file.string() << ": law '" << file.law_family << "' against its " << file.fe_runs.size()
              << " FE runs\n"
              << report.table();
    std::cout << (report.passed() ? "check passed\n" : "check FAILED: a residual exceeds its tolerance\n");
    return report.passed() ? 0 : 1;
  });
}
