// greenbody-calibrate check: a law file whose FE curves the law reproduces
// passes; one whose curves it misses fails on exactly that run and branch.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <variant>

#include "calibrate/cli/law_command.h"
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
    program.steps_per_segment = 1000;  // fine enough for the sampled pull-off peak (< 1 % low)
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
    // An FE bonded run ends where the bond has separated (fem stops there): no
    // zero-force samples after the last tension one, which the residual
    // approach check would take for the end of an unbonded unloading.
    std::size_t end = run.phase.size();
    while (end > 0 && run.phase[end - 1] != static_cast<int>(io::FePhase::tension)) --end;
    if (end > 0) {
      run.h_m.resize(end), run.F_N.resize(end), run.a_m.resize(end), run.phase.resize(end);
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
    // The residual approach (a table column interpolated across h_max: 5e-4
    // h_max) and the pull-off (the "FE" peak sampled at 1000 steps a segment
    // against the law's 5000: 0.9 %) are checked too, at the built-in limits.
    const bool sampled = r.branch == residual_approach_branch || r.branch == pull_off_branch;
    EXPECT_LT(r.rms, sampled ? 1e-2 : 1e-4) << r.run << " " << r.branch;
  }
  EXPECT_GE(checked, 10);  // load, unload, reload, tension and pull_off of both runs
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
  EXPECT_TRUE(check_law(file, {{"unload", 0.1}}).passed());
}

// A held-out run (role "held_out": not fitted) is checked like a fitted one,
// reported in its own section, and fails the check the same way.
TEST(LawCheck, HeldOutRunsAreCheckedAndReportedApart) {
  auto file = law_file_with_runs();
  auto& [held_name, held] = *file.fe_runs.rbegin();
  held.role = io::fe_run_held_out;
  const auto report = check_law(file);
  EXPECT_TRUE(report.passed());
  int held_rows = 0;
  for (const auto& r : report.rows) {
    EXPECT_EQ(r.held_out, r.run == held_name) << r.run;
    held_rows += r.held_out && r.samples > 0;
  }
  EXPECT_GE(held_rows, 3);
  const std::string table = report.table();
  EXPECT_NE(table.find("fitted FE runs:"), std::string::npos) << table;
  EXPECT_NE(table.find("held-out FE runs (not used in the fit):"), std::string::npos) << table;
  EXPECT_LT(table.find("fitted FE runs:"), table.find("held-out FE runs")) << table;
  EXPECT_GE(report.worst("load", true), 0.0);
  EXPECT_LT(report.worst("load", true), 1e-4);
  // No pull-off tolerance in this file: checked at the built-in limit all the same.
  EXPECT_GE(report.worst("pull_off", true), 0.0);
  EXPECT_LT(report.worst("pull_off", true), builtin_tolerance(pull_off_branch));

  for (std::size_t i = 0; i < held.F_N.size(); ++i)
    if (held.phase[i] == static_cast<int>(io::FePhase::load)) held.F_N[i] *= 1.05;
  const auto bad = check_law(file);
  EXPECT_FALSE(bad.passed());
  for (const auto& r : bad.rows) EXPECT_EQ(r.passed(), !(r.held_out && r.branch == "load")) << r.run << " " << r.branch;
}

TEST(LawCheck, TolerancesByBranchName) {
  const auto file = law_file_with_runs();
  // The branch with the largest residual, its tolerance set to half of it.
  BranchResidual largest;
  for (const auto& r : check_law(file).rows)
    if (r.rms > largest.rms) largest = r;
  ASSERT_GT(largest.rms, 0.0);
  const auto tightened = check_law(file, {{largest.branch, 0.5 * largest.rms}});
  EXPECT_FALSE(tightened.passed()) << largest.branch;
  EXPECT_THROW(check_law(file, {{"loading", 0.1}}), io::InputError);  // not a branch
  ToleranceOverrides t;
  parse_tolerance("pull_off=0.07", t);
  parse_tolerance("residual_approach=1e-3", t);
  EXPECT_DOUBLE_EQ(t.at("pull_off"), 0.07);
  EXPECT_DOUBLE_EQ(t.at("residual_approach"), 1e-3);
  for (const char* bad : {"pulloff=0.1", "load", "load=", "load=-1", "load=x", "load=nan", "=0.1"})
    EXPECT_THROW(parse_tolerance(bad, t), io::InputError) << bad;
  EXPECT_EQ(check_branches().size(), law_branches().size() + 3);
}

// One table of branches: the force branches in FePhase order, each branch's
// built-in limit, and the [tolerance] key of `law` (its default the limit,
// its doc what the residual measures) all come from check_branch_table().
TEST(LawCheckBranches, EveryBranchHasItsLimitAndItsToleranceKey) {
  const auto& table = check_branch_table();
  ASSERT_EQ(check_branches().size(), table.size());
  for (std::size_t b = 0; b < law_branches().size(); ++b) EXPECT_EQ(law_branches()[b], table[b].name);
  EXPECT_EQ(law_branches()[static_cast<int>(io::FePhase::tension)], "tension");
  const config::Schema schema = law_schema();
  for (std::size_t b = 0; b < table.size(); ++b) {
    EXPECT_EQ(check_branches()[b], table[b].name);
    EXPECT_GT(builtin_tolerance(table[b].name), 0.0) << table[b].name;
    const config::KeySpec* key = schema.find_key("tolerance." + table[b].name);
    ASSERT_NE(key, nullptr) << table[b].name;
    EXPECT_EQ(std::get<double>(key->default_value), builtin_tolerance(table[b].name)) << table[b].name;
    EXPECT_EQ(key->doc, table[b].residual);
  }
  EXPECT_DOUBLE_EQ(builtin_tolerance("load"), 0.02);  // issue 5's limits
  EXPECT_DOUBLE_EQ(builtin_tolerance(pull_off_branch), 0.05);
  EXPECT_THROW(builtin_tolerance("loading"), std::logic_error);
}

// The tangential stiffness row: k_t = 8 G* a of the law against 8 G* a of the
// "FE" on the compressive samples; an FE contact radius 50 % larger fails it.
TEST(LawCheck, TangentialStiffnessFollowsTheContactRadius) {
  auto file = law_file_with_runs();
  const auto report = check_law(file, {{"tangential_stiffness", 1e-3}});
  EXPECT_TRUE(report.passed());
  int rows = 0;
  for (const auto& r : report.rows)
    if (r.branch == tangential_stiffness_branch) {
      ++rows;
      EXPECT_GT(r.samples, 10);
      EXPECT_LT(r.rms, 1e-4) << r.run;
    }
  EXPECT_EQ(rows, 2);
  for (auto& a : file.fe_runs.begin()->second.a_m) a *= 1.5;
  for (const auto& r : check_law(file, {{"tangential_stiffness", 0.05}}).rows)
    if (r.branch == tangential_stiffness_branch) {
      EXPECT_EQ(r.passed(), r.run != file.fe_runs.begin()->first) << r.run;
    }
}

// contact_law.h5 keeps each run's role; a file written before roles (no
// attribute) reads as all fitted.
TEST(LawCheck, RunRolesRoundTripAndOlderFilesReadAsFitted) {
  auto file = law_file_with_runs();
  file.fe_runs.begin()->second.role = io::fe_run_held_out;
  const auto dir = std::filesystem::temp_directory_path() / ("law_roles_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "contact_law.h5";
  io::write_law_file(path, file);
  const auto back = io::read_law_file(path);
  for (const auto& [name, run] : file.fe_runs) EXPECT_EQ(back.fe_runs.at(name).role, run.role) << name;

  // The older layout: the same file without the role attributes.
  const hid_t h5 = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  for (const auto& [name, run] : file.fe_runs)
    EXPECT_GE(H5Adelete_by_name(h5, ("fe_runs/" + name).c_str(), "role", H5P_DEFAULT), 0) << name;
  H5Fclose(h5);
  const auto old = io::read_law_file(path);
  for (const auto& [name, run] : old.fe_runs) EXPECT_EQ(run.role, io::fe_run_fit) << name;
  EXPECT_TRUE(check_law(old).passed());

  // A role that is neither is refused, naming the object.
  const hid_t f2 = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const std::string first = "fe_runs/" + file.fe_runs.begin()->first;
  const hid_t g = H5Gopen2(f2, first.c_str(), H5P_DEFAULT);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);  // as the writer stores strings
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(g, "role", type, space, H5P_DEFAULT, H5P_DEFAULT);
  const char* role = "tested";
  H5Awrite(a, type, &role);
  H5Aclose(a), H5Sclose(space), H5Tclose(type), H5Gclose(g), H5Fclose(f2);
  try {
    io::read_law_file(path);
    ADD_FAILURE() << "a role 'tested' was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("role"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(first), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// A doctored file cannot loosen its own check: the forces of one run's
// loading branch scaled by 1.10 and /fit/tolerance set to 10 on every branch
// (written into the HDF5 file, as an editor would) still fail, at the built-in
// limits, and the table says the file's numbers were not used. --tolerance
// still overrides; a branch missing from /fit/tolerance is checked, not skipped.
TEST(LawCheck, TheFileCannotLoosenItsOwnTolerances) {
  auto file = law_file_with_runs();
  auto& [doctored_name, doctored] = *file.fe_runs.begin();
  for (std::size_t i = 0; i < doctored.F_N.size(); ++i)
    if (doctored.phase[i] == static_cast<int>(io::FePhase::load)) doctored.F_N[i] *= 1.10;
  file.fit.branches = check_branches();
  file.fit.tolerance.assign(check_branches().size(), 1e-3);
  const auto dir = std::filesystem::temp_directory_path() / ("law_tolerance_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "contact_law.h5";
  io::write_law_file(path, file);
  {
    const hid_t h5 = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(h5, 0);
    const hid_t d = H5Dopen2(h5, "fit/tolerance", H5P_DEFAULT);
    ASSERT_GE(d, 0);
    const std::vector<double> loose(check_branches().size(), 10.0);
    EXPECT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, loose.data()), 0);
    H5Dclose(d), H5Fclose(h5);
  }
  const io::LawFile loosened = io::read_law_file(path);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(loosened.fit.tolerance, std::vector<double>(check_branches().size(), 10.0));

  const auto report = check_law(loosened);
  const std::string table = report.table();
  std::cout << table;
  EXPECT_FALSE(report.passed());
  int failing = 0;
  for (const auto& r : report.rows) {
    EXPECT_EQ(r.tolerance, builtin_tolerance(r.branch)) << r.run << " " << r.branch;
    if (r.passed()) continue;
    ++failing;
    EXPECT_EQ(r.run, doctored_name);
    EXPECT_EQ(r.branch, "load");
    EXPECT_GT(r.rms, builtin_tolerance("load"));  // ~0.1 F_L/F_max: far above 0.02
  }
  EXPECT_EQ(failing, 1);
  ASSERT_EQ(report.limits.size(), check_branches().size());
  for (std::size_t b = 0; b < report.limits.size(); ++b) {
    EXPECT_EQ(report.limits[b].branch, check_branches()[b]);
    EXPECT_EQ(report.limits[b].tolerance, builtin_tolerance(check_branches()[b]));
    EXPECT_NE(report.limits[b].source.find("file asks 10, checked at"), std::string::npos) << report.limits[b].source;
  }
  EXPECT_NE(table.find("load                      2.000e-02   built-in (file asks 10, checked at 0.02"),
            std::string::npos) << table;

  // --tolerance overrides the built-in limit, both ways, and says so.
  const auto overridden = check_law(loosened, {{"load", 0.5}});
  EXPECT_TRUE(overridden.passed()) << overridden.table();
  EXPECT_EQ(overridden.limits.front().source, "--tolerance");
  EXPECT_FALSE(check_law(loosened, {{"unload", 1e-15}, {"load", 0.5}}).passed());

  // A tighter file tolerance applies (1e-3 < 0.02: the in-memory file above).
  const auto tight = check_law(file, {{"load", 0.5}});
  EXPECT_EQ(tight.limits[1].tolerance, 1e-3);  // unload
  EXPECT_NE(tight.limits[1].source.find("tighter than the built-in 0.03"), std::string::npos) << tight.limits[1].source;

  // A file without the residual-approach / pull-off entries: still checked, at the built-in limits.
  io::LawFile partial = file;
  partial.fit.branches = law_branches();
  partial.fit.tolerance.assign(law_branches().size(), 10.0);
  const auto partial_report = check_law(partial);
  EXPECT_FALSE(partial_report.passed());
  int extra_rows = 0;
  for (const auto& r : partial_report.rows)
    if (r.branch == residual_approach_branch || r.branch == pull_off_branch) {
      ++extra_rows;
      EXPECT_EQ(r.tolerance, builtin_tolerance(r.branch));
    }
  EXPECT_GE(extra_rows, 2);
  EXPECT_EQ(partial_report.limits[4].source, "built-in");  // residual_approach: the file has none
}

TEST(LawCheck, RefusesAFileWithoutRuns) {
  auto file = law_file_with_runs();
  file.fe_runs.clear();
  EXPECT_THROW(check_law(file), io::InputError);
}

// fem's contact radius is the outermost penetrating surface quadrature point:
// a staircase at or inside the continuum edge (steps of 0.04-0.065 R on the
// coarse mesh). Around a continuum law it must pass although its plateau
// samples alone miss the law by ~ step/sqrt(3) of a_max; the same staircase
// 25 % wide of the law must fail. (15 % wide gives 0.08 here, below the 0.10
// limit: the row is RMS/a_max over radii from 0 to a_max, so a uniform
// factor f shows as ~0.55 (f - 1).)
TEST(LawCheck, TangentialStiffnessReadsTheStaircaseRadiusAtItsCorners) {
  auto file = law_file_with_runs();
  const double step = 0.08 * R;  // a_max/R ~ 0.16 at h_max/R 0.05, 0.32 at 0.2: 2-4 steps
  const auto staircase = [&](double scale) {
    auto f = file;
    for (auto& [name, run] : f.fe_runs)
      for (auto& a : run.a_m) a = scale * step * std::floor(a / step + 1e-9);
    return f;
  };
  const double tolerance = builtin_tolerance(tangential_stiffness_branch);  // 0.10
  const auto on_law = staircase(1.0);
  const auto report = check_law(on_law);
  int rows = 0;
  for (const auto& r : report.rows) {
    if (r.branch != tangential_stiffness_branch) continue;
    ++rows;
    const auto& run = on_law.fe_runs.at(r.run);
    // Every compressive sample (what the row took before): the plateaus ~ reach the limit.
    double a_max = 0, sum = 0;
    int n = 0;
    const auto& exact = file.fe_runs.at(r.run).a_m;  // the law's own radius at these samples
    for (std::size_t i = 0; i < run.a_m.size(); ++i) a_max = std::max(a_max, run.a_m[i]);
    for (std::size_t i = 0; i < run.a_m.size(); ++i)
      if (run.phase[i] != static_cast<int>(io::FePhase::tension) && run.F_N[i] > 0)
        sum += (exact[i] - run.a_m[i]) * (exact[i] - run.a_m[i]), ++n;
    const double every_sample = std::sqrt(sum / n) / a_max;  // 0.09-0.2 here
    EXPECT_GT(every_sample, 0.8 * tolerance) << r.run << ": the staircase must be coarse enough to matter";
    EXPECT_LT(r.rms, every_sample / 5) << r.run;
    EXPECT_EQ(r.candidates, n) << r.run;
    EXPECT_GE(r.samples, 4) << r.run;
    EXPECT_LT(r.samples, n / 4) << r.run;  // corners only
    EXPECT_LT(r.rms, 0.02) << r.run;       // the corners sit on the law (1000 steps a segment)
    EXPECT_TRUE(r.passed()) << r.run;
  }
  EXPECT_EQ(rows, 2);
  for (const auto& r : check_law(staircase(1.25)).rows)
    if (r.branch == tangential_stiffness_branch) {
      EXPECT_GT(r.rms, tolerance) << r.run;
      EXPECT_FALSE(r.passed()) << r.run;
    }
}

}  // namespace
}  // namespace greenbody::calibrate
