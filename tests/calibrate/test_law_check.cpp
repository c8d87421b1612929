// greenbody-calibrate check: a law file whose FE curves the law reproduces
// passes; one whose curves it misses fails on exactly that run and branch.
#include <gtest/gtest.h>

#include "calibrate/law_check.h"
#include "common/errors.h"
#include "dem/law/law_tester.h"
#include "dem/law/sampling.h"

namespace greenbody::calibrate {
namespace {

constexpr double R = 50e-6;

// "FE runs" made by the preset itself, so the sampled law must match them to
// the table's interpolation error (< 1e-4).
io::LawFile law_file_with_runs() {
  const dem::ContactLaw preset(dem::ElasticPlasticAdhesiveNormal({}), {1.0});
  io::LawFile file;
  file.tables = dem::sample_tables(preset, R, dem::natural_reference_stress(preset));
  const auto pair = dem::ContactPair::particles(R, R, 1.0, 1.0, 0.0);
  for (const double x_max : {0.05, 0.2}) {
    dem::LoadProgram program;
    program.approach = {0.0, x_max * R, 0.5 * x_max * R, 0.9 * x_max * R, 0.0};
    program.tangential_displacement.assign(program.approach.size(), 0.0);
    program.steps_per_segment = 100;
    io::FeRun run;
    run.radius_m = R;
    run.h_max_over_R = x_max;
    double h_previous = 0;
    for (const auto& r : dem::run_law_test(preset, pair, program)) {
      run.h_m.push_back(r.approach);
      run.F_N.push_back(r.response.normal_force);
      run.a_m.push_back(r.response.contact_radius);
      const bool rising = r.approach > h_previous;
      h_previous = r.approach;
      io::FePhase phase = io::FePhase::unload;
      if (r.response.branch == dem::Branch::loading) phase = io::FePhase::load;
      else if (r.response.branch == dem::Branch::tension) phase = io::FePhase::tension;
      else if (rising) phase = io::FePhase::reload;
      run.phase.push_back(static_cast<int>(phase));
    }
    file.fe_runs["pair_h" + std::to_string(x_max)] = run;
  }
  file.fit.branches = law_branches();
  file.fit.tolerance = {1e-3, 1e-3, 1e-3, 1e-3};
  return file;
}

TEST(LawCheck, PassesWhenTheLawReproducesItsRuns) {
  const auto report = check_law(law_file_with_runs());
  std::cout << report.table();
  EXPECT_TRUE(report.passed());
  int checked = 0;
  for (const auto& r : report.rows) {
    checked += r.samples > 0;
    EXPECT_LT(r.rms, 1e-4) << r.run << " " << r.branch;
  }
  EXPECT_GE(checked, 6);  // load, unload, reload and tension of both runs
}

TEST(LawCheck, FailsOnTheRunAndBranchThatDrifted) {
  auto file = law_file_with_runs();
  auto& run = file.fe_runs.begin()->second;
  for (std::size_t i = 0; i < run.F_N.size(); ++i)
    if (run.phase[i] == static_cast<int>(io::FePhase::unload)) run.F_N[i] *= 1.05;
  const auto report = check_law(file);
  EXPECT_FALSE(report.passed());
  for (const auto& r : report.rows)
    EXPECT_EQ(r.passed(), !(r.run == file.fe_runs.begin()->first && r.branch == "unload")) << r.run << " " << r.branch;
  // A looser tolerance on that branch lets it pass.
  EXPECT_TRUE(check_law(file, {NAN, 0.1, NAN, NAN}).passed());
}

TEST(LawCheck, RefusesAFileWithoutRuns) {
  auto file = law_file_with_runs();
  file.fe_runs.clear();
  EXPECT_THROW(check_law(file), io::InputError);
}

}  // namespace
}  // namespace greenbody::calibrate
