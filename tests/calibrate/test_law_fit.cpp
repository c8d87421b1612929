// The contact-law fit end to end: `greenbody-calibrate law` on a stand-in FE
// solver whose granule-pair curves are the elastic-plastic adhesive preset
// (Hertz -> Storåkers loading, Thornton–Ning unloading; tests/calibrate/fake_fem.py),
// so the fitted tabulated law must give back the preset; and the pieces
// (unloading fit, bond strength) on curves of known parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "calibrate/cli/law_command.h"
#include "calibrate/law/bond_fit.h"
#include "calibrate/law/granule_strength.h"
#include "calibrate/law/law_fit.h"
#include "calibrate/law_check.h"
#include "common/errors.h"
#include "common/law_file.h"
#include "dem/law/contact_law.h"
#include "dem/law/tabulated_normal.h"
#include "scratch_dir.h"

namespace greenbody::calibrate {
namespace {

constexpr double R = 50e-6;
const dem::ElasticPlasticAdhesiveParameters truth{};  // E 1 GPa, nu 0.3, sigma_y 5 MPa, sigma_b 0.8 MPa, G_b 0.2 J/m^2

dem::LoadingPoint preset_loading(double h, double radius = R) {
  return dem::ElasticPlasticAdhesiveNormal(truth).loading(h, radius / 2);
}

class LawFitTest : public greenbody::testing::ScratchDirTest {
 protected:
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  // Pull-off tests made by the preset's own bond: F = sigma_b pi a_max^2, one pair of another size.
  std::filesystem::path pulloff_csv() const {
    std::string csv = "pair_id,granule_diameter_m,h_max_m,pull_off_force_N\n";
    int k = 0;
    for (const auto& [D, x] : std::vector<std::pair<double, double>>{{2 * R, 0.1}, {2 * R, 0.2}, {2 * R, 0.4}, {80e-6, 0.3}}) {
      const double a = preset_loading(x * D / 2, D / 2).contact_radius;
      char row[160];
      std::snprintf(row, sizeof row, "P%d,%.17g,%.17g,%.17g\n", ++k, D, x * D / 2, truth.bond_strength_Pa * M_PI * a * a);
      csv += row;
    }
    return write("pulloff.csv", csv);
  }
  config::Case law_case(const std::vector<std::string>& extra = {}) const {
    const auto material = write("material.toml",
                                "[material]\nmodel = \"j2\"\nyoungs_modulus_Pa = 1e9\npoisson_ratio = 0.3\n"
                                "yield_stress_Pa = 5e6\nhardening = \"linear\"\nhardening_modulus_Pa = 0\n");
    std::vector<std::string> sets = {
        "inputs.material=\"" + material.string() + "\"",
        "fem.executable=\"" + std::string(GREENBODY_SOURCE_DIR) + "/tests/calibrate/fake_fem.py\"",
        "runs.count=7", "runs.h_max_over_R_min=0.005", "bond.energy_J_per_m2=0.2"};
    sets.insert(sets.end(), extra.begin(), extra.end());
    return config::from_string(law_schema(), "", "law case", sets);
  }
};

TEST_F(LawFitTest, RecoversTheElasticPlasticPresetThroughTheDemLaw) {
  const auto c = law_case({"inputs.pulloff=\"" + pulloff_csv().string() + "\""});
  ASSERT_EQ(run_law(c, io::OutputDir(dir_ / "out"), "test", ""), 0);
  const io::LawFile file = io::read_law_file(dir_ / "out" / "contact_law.h5");
  const io::LawTables& t = file.tables;
  // 7 fitted runs and, between each two, a held-out one (the geometric midpoint).
  const auto count_role = [&](const char* role) {
    return std::count_if(file.fe_runs.begin(), file.fe_runs.end(), [&](const auto& r) { return r.second.role == role; });
  };
  ASSERT_EQ(count_role(io::fe_run_fit), 7);
  ASSERT_EQ(count_role(io::fe_run_held_out), 6);

  // Loading: Hertz and Storåkers are power laws, which log-log interpolation
  // of the FE samples reproduces exactly; the error sits at the kinks: a
  // log-slope jump J inside a sample interval of width Delta in ln h costs at
  // most J Delta/4 (the chord's largest distance from the bent line). Kinks of
  // the preset (normal_models.h): F bends by J = 1/2 at x_y (Hertz force =
  // Storåkers force); a by 1/4 at x_p (Hertz pressure = p_y) and at x_y.
  const double E_star = truth.youngs_modulus_Pa / (2 * (1 - 0.3 * 0.3)), p_y = 3 * truth.yield_stress_Pa;
  const double x_p = 0.5 * std::pow(3 * M_PI * p_y / (4 * E_star), 2);
  const double x_y = 0.5 * std::pow(3 * M_PI * p_y * truth.plastic_radius_factor / (2 * E_star), 2);
  const auto kink_error = [&](double x_k, double J) {
    // The sample interval around x_k of the shallowest run that reaches it (20 load steps).
    for (const auto& [name, run] : file.fe_runs)  // ordered by h_max (the names sort so)
      if (!run.held_out() && run.h_max_over_R >= x_k) {
        const double k = std::floor(x_k / (run.h_max_over_R / 20));
        return J * std::log((k + 1) / k) / 4;
      }
    return 1.0;
  };
  const double bound_F = kink_error(x_y, 0.5), bound_a = std::max(kink_error(x_p, 0.25), kink_error(x_y, 0.25));
  std::printf("kinks at h/R = %.4g, %.4g: interpolation bounds F %.2e, a %.2e\n", x_p, x_y, bound_F, bound_a);
  double worst_F = 0, worst_a = 0, worst_b = 0;
  for (std::size_t i = 0; i < t.h_over_R.size(); ++i) {
    const double x = t.h_over_R[i];
    if (x < 1e-4) continue;
    const auto L = preset_loading(x * R);
    worst_F = std::max(worst_F, std::abs(t.loading_force[i] * truth.yield_stress_Pa * R * R / L.force - 1));
    worst_a = std::max(worst_a, std::abs(t.loading_contact_radius[i] * R / L.contact_radius - 1));
    const double F_b = truth.bond_strength_Pa * M_PI * L.contact_radius * L.contact_radius;
    worst_b = std::max(worst_b, std::abs(t.pull_off_force[i] * truth.yield_stress_Pa * R * R / F_b - 1));
    // The stand-in's tension is the law's own envelope at G_b = 0.2 (fake_fem.py).
    EXPECT_NEAR(t.bond_energy_J_per_m2[i], 0.2, 2e-3) << "h/R = " << x;
  }
  std::printf("worst relative error: loading force %.2e, contact radius %.2e, pull-off %.2e\n", worst_F, worst_a, worst_b);
  EXPECT_LT(worst_F, bound_F);
  EXPECT_LT(worst_a, bound_a);
  EXPECT_LT(worst_b, 2 * bound_a + 1e-9);  // F_b ~ a^2

  // Unloading at every run: Thornton–Ning's h_r and n = 3/2, a ~ xi^{1/2}: the
  // fitted form is exact, so only the solver's tolerance remains.
  for (const auto& [name, run] : file.fe_runs) {
    if (run.held_out()) continue;  // off the table nodes: checked below through the law
    const double h_max = run.h_max_over_R * R;
    const auto L = preset_loading(h_max);
    const double h_r = h_max - 3 * L.force / (4 * E_star * L.contact_radius);
    const auto node = std::lower_bound(t.h_over_R.begin(), t.h_over_R.end(), run.h_max_over_R * (1 - 1e-9));
    const std::size_t i = node - t.h_over_R.begin();
    ASSERT_NEAR(t.h_over_R[i] / run.h_max_over_R, 1.0, 1e-9) << name << ": the runs sit on table nodes";
    EXPECT_NEAR(t.residual_approach[i] * R / h_max, h_r / h_max, 1e-6) << name;
    EXPECT_NEAR(t.unloading_force_exponent[i], 1.5, 1e-5) << name;
    EXPECT_NEAR(t.unloading_radius_exponent[i], 0.5, 1e-5) << name;
  }

  // Bond strength from the pull-off tests (the FE contact radius at their h_max).
  const auto& p = file.parameters;
  const auto at = std::find(p.names.begin(), p.names.end(), "bond_strength_Pa") - p.names.begin();
  ASSERT_LT(static_cast<std::size_t>(at), p.names.size());
  // Inverse FE of the pull-off tests through the stand-in's bonded pair runs:
  // exact, whose pull-off sigma_b pi a_max^2 does not depend on G_b, so G_b is
  // not identifiable and stays the case's.
  EXPECT_NEAR(p.values[at] / truth.bond_strength_Pa, 1.0, 1e-3);
  EXPECT_EQ(p.covariance.size(), p.names.size() * p.names.size());
  EXPECT_EQ(std::count(p.names.begin(), p.names.end(), "bond_energy_J_per_m2"), 0);
  EXPECT_NE(file.provenance.command.find("by inverse FE"), std::string::npos) << file.provenance.command;
  EXPECT_NE(file.provenance.command.find("G_b not identifiable"), std::string::npos) << file.provenance.command;
  EXPECT_NE(file.provenance.command.find("kept from the case"), std::string::npos) << file.provenance.command;

  // The check (the DEM's law against the stored FE curves) passes with margin.
  const auto report = check_law(file);
  std::cout << report.table();
  EXPECT_TRUE(report.passed());
  int hr_rows = 0, pull_off_rows = 0, held_out_hr = 0;
  for (const auto& r : report.rows) {
    if (r.samples > 0 && !r.held_out) {
      EXPECT_LT(r.rms, 0.2 * r.tolerance) << r.run << " " << r.branch;
    }
    hr_rows += r.branch == residual_approach_branch;
    held_out_hr += r.held_out && r.branch == residual_approach_branch;
    if (r.branch == pull_off_branch) {
      ++pull_off_rows;
      if (!r.held_out) {
        EXPECT_LT(r.rms, 1e-3) << r.run << ": the law's envelope is the stand-in's";
      }
    }
  }
  EXPECT_EQ(hr_rows, 13);
  EXPECT_EQ(held_out_hr, 6);
  EXPECT_EQ(pull_off_rows, 13);
  // Between the fitted runs the law interpolates h_r and n in ln h_max: the
  // held-out rows measure that error, which is not zero (Thornton–Ning's h_r
  // is not linear in ln h_max), but within the tolerances.
  std::printf("held-out worst: load %.3e unload %.3e residual_approach %.3e pull_off %.3e\n", report.worst("load", true),
              report.worst("unload", true), report.worst(residual_approach_branch, true),
              report.worst(pull_off_branch, true));
  EXPECT_GT(report.worst(residual_approach_branch, true), 0.0);

  // A doctored run fails the check on that run and branch only.
  io::LawFile doctored = file;
  auto& run = doctored.fe_runs.begin()->second;
  for (std::size_t k = 0; k < run.F_N.size(); ++k)
    if (run.phase[k] == static_cast<int>(io::FePhase::load)) run.F_N[k] *= 1.1;
  const auto bad = check_law(doctored);
  EXPECT_FALSE(bad.passed());
  for (const auto& r : bad.rows)
    if (r.branch == "load") {
      EXPECT_EQ(r.passed(), r.run != doctored.fe_runs.begin()->first) << r.run;
    }

  // A pull-off 10 % off (the tension branch of the deepest run scaled) fails
  // on that run's pull_off row only; its tension RMS (~1 % of F_max) still passes.
  io::LawFile pulled = file;
  auto& deep = pulled.fe_runs.rbegin()->second;
  for (std::size_t k = 0; k < deep.F_N.size(); ++k)
    if (deep.phase[k] == static_cast<int>(io::FePhase::tension)) deep.F_N[k] *= 1.1;
  int failed = 0;
  for (const auto& r : check_law(pulled).rows) {
    failed += !r.passed();
    if (r.branch == pull_off_branch && r.run == pulled.fe_runs.rbegin()->first) {
      EXPECT_FALSE(r.passed());
      EXPECT_NEAR(r.rms, 1 - 1 / 1.1, 2e-3);
    }
  }
  EXPECT_EQ(failed, 1);
}

TEST_F(LawFitTest, WithoutPullOffTestsTheBondComesFromTheCase) {
  // Three runs over two decades of h_max/R: the held-out midpoints miss the
  // law's interpolated unloading by up to 7 % (the held-out check works), so
  // none here: this test is about where the bond comes from.
  const auto c = law_case({"bond.strength_Pa=1e6", "runs.count=3", "runs.holdout=false"});
  ASSERT_EQ(run_law(c, io::OutputDir(dir_ / "out"), "test", ""), 0);
  const io::LawFile file = io::read_law_file(dir_ / "out" / "contact_law.h5");
  EXPECT_NE(file.provenance.command.find("bond parameters from the case file"), std::string::npos);
  const std::size_t i = file.tables.h_over_R.size() - 1;
  const double a = file.tables.loading_contact_radius[i];
  // Bonded stand-in runs at sigma_b = 1 MPa: the law's strength fitted to them is that.
  EXPECT_NEAR(file.tables.pull_off_force[i] / (1e6 * M_PI * a * a / 5e6), 1.0, 1e-3);
  EXPECT_EQ(std::count(file.parameters.names.begin(), file.parameters.names.end(), "bond_strength_Pa"), 0);
}

TEST_F(LawFitTest, BadInputsAreRefusedBeforeAnyFeRun) {
  write("bad_pulloff.csv", "pair_id,granule_diameter_m,h_max_m,pull_off_force_N\nP1,-1e-4,5e-6,1e-3\n");
  try {
    run_law(law_case({"inputs.pulloff=\"" + (dir_ / "bad_pulloff.csv").string() + "\""}), io::OutputDir(dir_ / "out"), "t", "");
    FAIL() << "a negative diameter must be refused";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_pulloff.csv:2"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "fe_runs"));
  EXPECT_THROW(run_law(law_case({"inputs.material=\"" + (dir_ / "missing.toml").string() + "\""}),
                       io::OutputDir(dir_ / "out"), "t", ""),
               io::InputError);
}

// The FE contact radius moves from one surface quadrature point to the next
// (law_fit.cpp): a staircase a_q = Delta floor(a/Delta) under a(h) = sqrt(0.6 R h),
// Delta = 0.033 R (the coarse mesh's step), 40 load steps to h/R = 0.3. The
// law's a_L runs through the steps' leading corners: within 7.1 % of a(h) over
// h/R 0.05-0.3 (one load step's growth at h/R 0.05), where interpolating every
// sample (the plateaus too) is 13 % off.
TEST(LawContactRadius, LeavesOutTheFeRadiiThatLagBehindTheContactEdge) {
  io::FeRun run;
  run.radius_m = R;
  run.h_max_over_R = 0.3;
  const double step = 0.033;
  for (int k = 1; k <= 40; ++k) {
    const double x = 0.3 * k / 40;
    run.h_m.push_back(x * R);
    run.F_N.push_back(1e-3 * std::pow(x, 1.2));
    run.a_m.push_back(R * step * std::floor(std::sqrt(0.6 * x) / step));
    run.phase.push_back(static_cast<int>(io::FePhase::load));
  }
  double worst = 0;
  for (int i = 0; i <= 500; ++i) {
    const double x = 0.05 + 0.25 * i / 500;
    worst = std::max(worst, std::abs(fe_contact_radius_over_R({run}, x) / std::sqrt(0.6 * x) - 1));
  }
  std::printf("staircase contact radius: worst relative error of a_L %.4f\n", worst);
  EXPECT_LT(worst, 0.075);
  // Beyond the deepest kept sample: a ~ h^{1/2} from it, not the jump's slope.
  const double beyond = fe_contact_radius_over_R({run}, 0.3);
  EXPECT_LT(std::abs(beyond / std::sqrt(0.6 * 0.3) - 1), 0.075) << beyond;
}

// The bond between and at the FE runs (law_fit.h): the FE bonds the area it
// had in contact at h_max, whose radius moves in steps of one surface
// quadrature point, so its pull-off jumps with that staircase while
// F_b/(pi a_FE^2) is smooth. Stand-in runs: a staircase radius a_q = Delta
// floor(a/Delta) under a = sqrt(0.6 R h) (Delta = 0.033 R, the coarse mesh's
// step), F_b,FE = sigma(x) pi a_q(x)^2 with sigma = sigma_0 x^{p-1} (a smooth
// F_b ~ h^p at fixed area ratio), p = 1.3; a tension branch of another shape
// than the law's. Through the DEM's own law: the pull-off at every fitted run
// is the FE's to 1e-9 (envelope) and to 1e-3 as driven (law_bond_response's
// sampling of the peak: 1.7e-4 measured); at held-out h_max between the runs it is within the
// bound of interpolating sigma linearly in ln h_max, (Delta ln h)^2/8 (p-1)^2.
namespace {
constexpr double stair = 0.033, sigma_0 = 1.5e6, exponent_p = 1.3;
double staircase_radius_over_R(double x) { return stair * std::floor(std::sqrt(0.6 * x) / stair); }
double stand_in_pull_off(double x) {
  const double a = staircase_radius_over_R(x) * R;
  return sigma_0 * std::pow(x, exponent_p - 1) * M_PI * a * a;
}
// Load in 40 steps to x, unload (F_max xi^1.5, h_r = 0.8 h_max) to zero, then
// tension T = F_b (s/s_p) exp(1 - s/s_p) with s the opening below h_r.
io::FeRun stand_in_bonded_run(double x) {
  io::FeRun run;
  run.radius_m = R;
  run.h_max_over_R = x;
  const auto add = [&](double h, double F, double a, io::FePhase phase) {
    run.h_m.push_back(h), run.F_N.push_back(F), run.a_m.push_back(a), run.phase.push_back(static_cast<int>(phase));
  };
  const auto F_load = [](double h) { return 2e-2 * std::pow(h / R, 1.2); };
  for (int k = 1; k <= 40; ++k) {
    const double h = x * R * k / 40;
    add(h, F_load(h), R * staircase_radius_over_R(h / R), io::FePhase::load);
  }
  const double h_max = x * R, h_r = 0.8 * h_max, a_max = run.a_m.back(), F_max = run.F_N.back();
  for (int k = 1; k <= 20; ++k) {
    const double xi = 1 - k / 20.0, h = h_r + xi * (h_max - h_r);
    add(h, F_max * std::pow(xi, 1.5), a_max * std::sqrt(xi), io::FePhase::unload);
  }
  const double F_b = stand_in_pull_off(x), s_p = 0.01 * h_max;
  for (int k = 1; k <= 60; ++k) {
    const double s = 6 * s_p * k / 60;
    add(h_r - s, -F_b * (s / s_p) * std::exp(1 - s / s_p), 0.0, io::FePhase::tension);
  }
  return run;
}
}  // namespace

TEST(LawBond, PullOffIsTheFeAtFittedRunsAndInterpolatedOnTheBondedAreaBetween) {
  const std::vector<double> grid = law_run_grid(0.02, 0.5, 4, 40);  // a factor 2.9 between runs
  std::vector<io::FeRun> runs;
  std::vector<UnloadingFit> fits;
  for (double x : grid) runs.push_back(stand_in_bonded_run(x));
  for (const io::FeRun& run : runs) fits.push_back(fit_unloading(run, fe_contact_radius_over_R(runs, run.h_max_over_R)));
  LawFitOptions o;
  o.reference_stress_Pa = 5e6;
  o.youngs_modulus_Pa = 1e9;
  o.radius_m = R;
  o.bond_strength_Pa = sigma_0;
  o.bond_energy_J_per_m2 = 1.0;
  for (const LawBondFit& b : fit_law_bond(runs, fits, o)) o.bond_at_runs.push_back(b.bond);
  ASSERT_EQ(o.bond_at_runs.size(), runs.size());
  const io::LawTables t = build_law_tables(runs, fits, o);
  const dem::TabulatedNormal law(t);
  const auto envelope_pull_off = [&](double x) {
    const double h = x * R;
    const auto L = law.loading(h, R / 2);
    return law.bond_envelope(h, R / 2, law.unloading_branch(h, R / 2, L)).pull_off_force;
  };
  for (const io::FeRun& run : runs) {
    const double F_b = fe_pull_off_force(run);
    EXPECT_NEAR(envelope_pull_off(run.h_max_over_R) / F_b, 1.0, 1e-9) << "h_max/R = " << run.h_max_over_R;
    EXPECT_NEAR(law_bond_response(t, run).pull_off_N / F_b, 1.0, 1e-3) << "h_max/R = " << run.h_max_over_R;
  }
  // Held out: every table node between two runs (the check's held-out runs
  // sit on nodes) that lies inside a plateau of the staircase which the
  // shallowest fitted run reaching it samples on both sides (its load steps
  // bracket the held-out h_max on the same step). Linear interpolation of
  // e^{cu}, u = ln h, over Delta u errs by at most (c Delta)^2/8 of the
  // largest value, e^{|c| Delta} times the smallest.
  double worst = 0;
  int held_out = 0;
  const double c = exponent_p - 1;
  for (std::size_t j = 0; j + 1 < grid.size(); ++j) {
    const double delta = std::log(grid[j + 1] / grid[j]);
    const double bound = c * c * delta * delta / 8 * std::exp(std::abs(c) * delta);
    const int nodes = static_cast<int>(std::lround(delta / std::log(10.0) * 40));
    for (int k = 1; k < nodes; ++k) {
      const double x = grid[j] * std::pow(10.0, k / 40.0);
      const double dx = grid[j + 1] / 40;  // that run's load step
      const double below = std::floor(x / dx) * dx, above = below + dx;
      if (staircase_radius_over_R(below) != staircase_radius_over_R(above)) continue;  // a jump in between
      ++held_out;
      const double error = std::abs(envelope_pull_off(x) / stand_in_pull_off(x) - 1);
      EXPECT_LT(error, bound) << "h_max/R = " << x;
      worst = std::max(worst, error / bound);
    }
  }
  std::printf("held-out pull-off: %d h_max, worst error %.3f of the interpolation bound\n", held_out, worst);
  EXPECT_GE(held_out, 8);
}

TEST(UnloadingFit, RecoversResidualApproachAndExponentOfAPowerLawCurve) {
  // F = F_max xi^n with n = 2.2 (not the start value 3/2), h_r = 0.6 h_max, and a = a_max xi^0.4.
  io::FeRun run;
  run.radius_m = R;
  run.h_max_over_R = 0.2;
  const double h_max = 0.2 * R, h_r = 0.6 * h_max, F_max = 0.01, a_max = 10e-6;
  for (int k = 0; k <= 10; ++k) {
    run.h_m.push_back(h_max * k / 10), run.F_N.push_back(F_max * std::pow(k / 10.0, 1.3)), run.a_m.push_back(0);
    run.phase.push_back(0);
  }
  run.a_m.back() = a_max;
  for (int k = 1; k <= 12; ++k) {
    const double h = h_max - k * (h_max - h_r) / 12 * 1.0;
    const double xi = (h - h_r) / (h_max - h_r);
    run.h_m.push_back(h), run.F_N.push_back(F_max * std::pow(xi, 2.2)), run.a_m.push_back(a_max * std::pow(xi, 0.4));
    run.phase.push_back(1);
  }
  const UnloadingFit f = fit_unloading(run, a_max / R);
  EXPECT_NEAR(f.residual_approach_over_R, 0.6 * 0.2, 1e-7);
  EXPECT_NEAR(f.force_exponent, 2.2, 1e-5);
  EXPECT_NEAR(f.radius_exponent, 0.4, 1e-9);
  EXPECT_TRUE(f.radius_exponent_fitted);
  EXPECT_LT(f.rms, 1e-7);
  // A run whose unloading stopped before zero force: h_r and n both fitted, from the shape alone.
  for (int drop = 0; drop < 3; ++drop) run.h_m.pop_back(), run.F_N.pop_back(), run.a_m.pop_back(), run.phase.pop_back();
  const UnloadingFit g = fit_unloading(run, a_max / R);
  EXPECT_NEAR(g.residual_approach_over_R, 0.6 * 0.2, 1e-6);
  EXPECT_NEAR(g.force_exponent, 2.2, 1e-4);
  EXPECT_TRUE(std::isfinite(g.force_exponent_se) && std::isfinite(g.residual_approach_se));
}

// The unloading contact radius on fem's staircase (law_fit.cpp): the FE's
// radius is the outermost penetrating surface quadrature point, a_q = Delta
// floor(a/Delta), under a continuum a = a_c(h_max) xi^m on unloading and
// a_c = sqrt(0.6 R h) on loading (Delta = 0.033 R, the coarse mesh's step:
// a_max 3 steps at h_max/R 0.02, as the shallowest runs; 40 load and 40
// unload steps, h_r = 0.6 h_max). The DEM unloads from the law's a_L(h_max)
// (the leading corners, 0.5 % below a_c here), so m fitted on the
// contact-edge samples against it comes back within 0.03 (10 %) of the truth
// (0.318: the edge samples sit up to one step's drop below the continuum),
// and the law's radius meets the check's samples within 2 % of a_max (0.7 %).
// The former fit, ln(a/a_q(h_max)) on every unloading sample against the
// FE's last loading radius (a plateau 10 % below a_c), gives m = 0.409 here
// and, from a_L, an RMS of 7.9 % of a_max on those samples.
TEST(UnloadingFit, RadiusExponentAgainstTheLawsRadiusOnTheFeStaircase) {
  const double x = 0.02, step = 0.033, m_true = 0.3, h_max = x * R, h_r = 0.6 * h_max;
  const auto staircase = [&](double a) { return R * step * std::floor(a / (R * step) + 1e-12); };
  const auto a_c = [&](double h) { return std::sqrt(0.6 * R * h); };
  io::FeRun run;
  run.radius_m = R;
  run.h_max_over_R = x;
  const auto add = [&](double h, double F, double a, io::FePhase phase) {
    run.h_m.push_back(h), run.F_N.push_back(F), run.a_m.push_back(a), run.phase.push_back(static_cast<int>(phase));
  };
  for (int k = 1; k <= 40; ++k) {
    const double h = h_max * k / 40;
    add(h, 1e-3 * std::pow(h / R, 1.2), staircase(a_c(h)), io::FePhase::load);
  }
  const double F_max = run.F_N.back();
  for (int k = 1; k <= 40; ++k) {
    const double xi = 1 - k / 40.0;
    add(h_r + xi * (h_max - h_r), F_max * std::pow(xi, 1.5), staircase(a_c(h_max) * std::pow(xi, m_true)),
        io::FePhase::unload);
  }
  const double a_L = fe_contact_radius_over_R({run}, x) * R;
  const UnloadingFit f = fit_unloading(run, a_L / R);
  ASSERT_TRUE(f.radius_exponent_fitted);
  std::printf("staircase unloading radius: a_L(h_max)/a_c %.4f, m = %.4f +- %.2g (truth %.2f)\n", a_L / a_c(h_max),
              f.radius_exponent, f.radius_exponent_se, m_true);
  EXPECT_NEAR(f.radius_exponent, m_true, 0.03);
  EXPECT_TRUE(std::isfinite(f.radius_exponent_se) && f.radius_exponent_se > 0);
  // The check's measure on the same samples: RMS(a_L xi^m - a_FE)/a_max.
  double sum = 0;
  int n = 0;
  for (const std::size_t i : fe_contact_edge_samples(run, io::FePhase::unload)) {
    const double xi = (run.h_m[i] / h_max - 1) / (1 - f.residual_approach_over_R / x) + 1;
    if (!(run.F_N[i] > 0) || !(xi > 0)) continue;
    const double d = a_L * std::pow(xi, f.radius_exponent) - run.a_m[i];
    sum += d * d, ++n;
  }
  ASSERT_GE(n, 3);
  EXPECT_LT(std::sqrt(sum / n) / staircase(a_c(h_max)), 0.02) << n << " samples";
}

TEST(BondStrengthFit, RecoversSigmaBWithAStandardErrorThatCoversTheError) {
  // Forces with a known relative scatter (+-5 %, alternating): sigma_b within its standard error.
  std::vector<PullOffTest> tests;
  const double sigma_b = 0.8e6;
  for (int k = 0; k < 8; ++k) {
    const double a = (5 + k) * 1e-6;
    tests.push_back({"P" + std::to_string(k), 100e-6, 1e-6 * (k + 1), sigma_b * M_PI * a * a * (k % 2 ? 1.05 : 0.95)});
  }
  const auto fit = fit_bond_strength(tests, [](double, double h) { return 4e-6 + h; });
  EXPECT_NEAR(fit.strength, sigma_b, 2 * fit.strength_se);
  EXPECT_NEAR(fit.rms_relative, 0.05, 0.005);
}

// The closed-form start of the inverse bond fit: F_b = sigma_b pi a_max^2 on
// the FE loading contact radius, each test at its own size (a ~ R at equal
// h/R). A power-law a(h) is interpolated exactly, so sigma_b comes back to
// rounding; a test deeper than the loading run is refused.
TEST(BondStrengthFit, ClosedFormStartOnTheFeLoadingContactRadius) {
  io::FeRun loading;
  loading.radius_m = R;
  loading.h_max_over_R = 0.5;
  for (int k = 0; k <= 20; ++k) {
    const double x = 0.5 * k / 20;
    loading.h_m.push_back(x * R), loading.F_N.push_back(1e-3 * std::pow(x, 1.3));
    loading.a_m.push_back(R * std::sqrt(0.7 * x)), loading.phase.push_back(0);
  }
  const double sigma_b = 0.8e6;
  std::vector<PullOffTest> tests;
  for (const auto& [D, x] : std::vector<std::pair<double, double>>{{100e-6, 0.1}, {100e-6, 0.37}, {80e-6, 0.25}}) {
    const double a = D / 2 * std::sqrt(0.7 * x);
    tests.push_back({"P", D, x * D / 2, sigma_b * M_PI * a * a});
  }
  const auto start = closed_form_bond_start(tests, loading);
  EXPECT_NEAR(start.strength / sigma_b, 1.0, 1e-9);
  EXPECT_NEAR(start.contact_radius[2], 40e-6 * std::sqrt(0.7 * 0.25), 1e-15);
  tests.push_back({"deep", 100e-6, 0.55 * 50e-6, 1e-3});
  EXPECT_THROW(closed_form_bond_start(tests, loading), io::InputError);
}

}  // namespace
}  // namespace greenbody::calibrate
