#include "calibrate/law_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/errors.h"
#include "dem/law/contact_law.h"
#include "dem/law/law_tester.h"

namespace greenbody::calibrate {

const std::vector<std::string>& law_branches() {
  static const std::vector<std::string> names = {"load", "unload", "reload", "tension"};
  return names;
}

namespace {
// The FE run is a granule pair flattened against its symmetry plane: an equal
// pair of the run's radius, driven through the run's approach history. Masses
// do not matter without damping.
std::vector<dem::LawTestRecord> drive(const dem::ContactLaw& law, const io::FeRun& run) {
  const dem::ContactPair pair = dem::ContactPair::particles(run.radius_m, run.radius_m, 1.0, 1.0, 0.0);
  dem::LoadProgram program;
  program.approach = run.h_m;
  program.tangential_displacement.assign(run.h_m.size(), 0.0);
  program.steps_per_segment = 1;
  return dem::run_law_test(law, pair, program);
}
}  // namespace

bool CheckReport::passed() const {
  return std::all_of(rows.begin(), rows.end(), [](const BranchResidual& r) { return r.passed(); });
}

std::string CheckReport::table() const {
  std::string out = "run                      branch    samples   rms/F_max   tolerance   result\n";
  char line[160];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%-24s %-9s %7d   %9.3e   %9.3e   %s\n", r.run.c_str(), r.branch.c_str(),
                  r.samples, r.rms, r.tolerance, r.samples == 0 ? "-" : (r.passed() ? "ok" : "FAIL"));
    out += line;
  }
  return out;
}

CheckReport check_law(const io::LawFile& file, const std::vector<double>& override_tolerance) {
  if (file.fe_runs.empty())
    throw io::InputError("contact_law.h5 has no /fe_runs: there is nothing to check the law against (a file made by "
                         "`greenbody-dem law-table` holds only a sampled preset; `greenbody-calibrate law` stores "
                         "the FE curves it fitted)");
  const auto& names = law_branches();
  std::vector<double> tolerance(names.size(), NAN);
  for (std::size_t b = 0; b < names.size(); ++b) {
    const auto it = std::find(file.fit.branches.begin(), file.fit.branches.end(), names[b]);
    if (it != file.fit.branches.end()) tolerance[b] = file.fit.tolerance[it - file.fit.branches.begin()];
    if (b < override_tolerance.size() && !std::isnan(override_tolerance[b])) tolerance[b] = override_tolerance[b];
  }
  const dem::ContactLaw law(dem::TabulatedNormal(file.tables), dem::DampingParameters{1.0});
  double hr_tolerance = NAN;
  if (const auto it = std::find(file.fit.branches.begin(), file.fit.branches.end(), residual_approach_branch);
      it != file.fit.branches.end())
    hr_tolerance = file.fit.tolerance[it - file.fit.branches.begin()];
  if (override_tolerance.size() > names.size() && !std::isnan(override_tolerance[names.size()]))
    hr_tolerance = override_tolerance[names.size()];

  CheckReport report;
  for (const auto& [name, run] : file.fe_runs) {
    const auto records = drive(law, run);
    double F_max = 0;
    for (const double F : run.F_N) F_max = std::max(F_max, std::abs(F));
    std::vector<double> sum(names.size(), 0.0);
    std::vector<int> count(names.size(), 0);
    for (std::size_t i = 0; i < run.h_m.size(); ++i) {
      const int b = run.phase[i];
      const double d = records[i].response.normal_force - run.F_N[i];
      sum[b] += d * d;
      ++count[b];
    }
    for (std::size_t b = 0; b < names.size(); ++b) {
      BranchResidual r;
      r.run = name;
      r.branch = names[b];
      r.samples = count[b];
      r.rms = count[b] > 0 && F_max > 0 ? std::sqrt(sum[b] / count[b]) / F_max : 0.0;
      r.tolerance = tolerance[b];
      if (r.samples > 0 && std::isnan(r.tolerance))
        throw io::InputError("contact_law.h5: /fit/tolerance has no entry for branch '" + names[b] + "' (run '" +
                             name + "' has " + std::to_string(r.samples) +
                             " samples on it); give one with --tolerance-" + names[b]);
      report.rows.push_back(r);
    }
    // Residual approach: where the FE unloading reached zero force (fem stops there, within 1e-4 h_max).
    const std::size_t last = run.h_m.size() - 1;
    if (!std::isnan(hr_tolerance) && run.phase[last] == static_cast<int>(io::FePhase::unload) &&
        run.F_N[last] <= 1e-3 * F_max) {
      double h_max = 0;
      for (std::size_t i = 0; i < run.h_m.size(); ++i) h_max = std::max(h_max, run.h_m[i]);
      BranchResidual r;
      r.run = name;
      r.branch = residual_approach_branch;
      r.samples = 1;
      r.rms = h_max > 0 ? std::abs(records[last].residual_approach - run.h_m[last]) / h_max : 0.0;
      r.tolerance = hr_tolerance;
      report.rows.push_back(r);
    }
  }
  return report;
}

std::vector<double> law_forces(const io::LawFile& file, const io::FeRun& run) {
  const dem::ContactLaw law(dem::TabulatedNormal(file.tables), dem::DampingParameters{1.0});
  std::vector<double> F;
  for (const auto& r : drive(law, run)) F.push_back(r.response.normal_force);
  return F;
}

}  // namespace greenbody::calibrate
