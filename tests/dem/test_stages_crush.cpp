// Particle fracture, force-controlled walls, checkpoints/resume and the crush
// of a saved compact (issue 6, points 2, 3, 4 and 6).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/atomic_file.h"
#include "common/case_file.h"
#include "dem/engine/engine.h"
#include "dem/law/law_tester.h"
#include "dem/stages/crush.h"
#include "dem/stages/die_compaction.h"
#include "dem/stages/fracture.h"
#include "common/law_file.h"
#include "dem/law/sampling.h"
#include "law_fixtures.h"

namespace greenbody::dem {
namespace {

namespace fs = std::filesystem;
using testing::elastic_plastic_law;
using testing::R;

constexpr double granule_density = 6936.0;  // kg/m^3

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("greenbody_test_crush_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// summary.json without its wall time (the only line a rerun may change).
std::string summary_without_wall_time(const fs::path& file) {
  std::istringstream in(slurp(file));
  std::string line, kept;
  while (std::getline(in, line))
    if (line.find("wall_time_s") == std::string::npos) kept += line + "\n";
  return kept;
}

// One granule between two flat platens closing at `speed` (each at half).
Engine plate_test(const ContactLaw& law, double speed, double friction = 0.3) {
  Particles p;
  p.add(Vec3(0, 0, R), R, granule_density);
  std::vector<Wall> walls{Wall::plane("lower", Vec3::Zero(), Vec3::UnitZ(), friction),
                          Wall::plane("upper", Vec3(0, 0, 2 * R), -Vec3::UnitZ(), friction)};
  for (Wall& w : walls) w.velocity = 0.5 * speed * w.normal;
  EngineSettings s;
  s.skin = 0.2 * R;
  s.time_step = 1e-8;
  Engine e(law, std::move(p), std::move(walls), s);
  e.setup();
  const double dt = 0.2 * e.time_step_limits().rayleigh_time;
  e.set_time_step(dt);
  return e;
}

// A granule crushed between two platens in the DEM gives the plate-test curve
// of its law: the law tester driving one granule–wall contact to half the
// platen closure (DESIGN.md: each side is flattened by h/2). Then, with
// fracture on, it breaks when the platen force reaches its fracture force,
// and afterwards carries no more than the residual cap, with its mass kept.
TEST(StagesFracture, SingleGranuleFollowsThePlateTestAndBreaksAtItsFractureForce) {
  const ContactLaw law = elastic_plastic_law();
  const double speed = 0.01;  // m/s: quasi-static (the granule sits still between symmetric platens)
  Engine e = plate_test(law, speed);
  std::vector<double> half_closure, platen_force;
  while (e.walls()[0].pressing_displacement() + e.walls()[1].pressing_displacement() < 0.2 * R) {
    e.step();
    half_closure.push_back(e.walls()[1].pressing_displacement());
    platen_force.push_back(e.walls()[1].compressive_force());
  }
  ASSERT_GT(half_closure.size(), 1000u);
  // The law tester through the same approaches (monotonic loading).
  LoadProgram program;
  program.approach = {0.0};
  for (const double h : half_closure) program.approach.push_back(h);
  program.tangential_displacement.assign(program.approach.size(), 0.0);
  program.steps_per_segment = 1;
  const auto records = run_law_test(law, ContactPair::wall(R, e.particles().mass[0], 0.3), program);
  const double F_max = platen_force.back();
  double worst = 0;
  for (std::size_t k = 0; k < half_closure.size(); ++k) {
    const double F_law = records[k + 1].response.normal_force;
    if (F_law < 0.01 * F_max) continue;
    worst = std::max(worst, std::abs(platen_force[k] - F_law) / F_law);
  }
  std::printf("[ plate   ] DEM platen force vs law tester: worst relative difference %.3e over %zu steps\n", worst,
              half_closure.size());
  EXPECT_LT(worst, 1e-3) << "DEM plate test vs law tester, relative force difference";
  EXPECT_NEAR(e.particles().position[0].z(), R, 1e-12);

  // Fracture at F_f = 60 % of the force reached above.
  const double F_f = 0.6 * F_max;
  Engine f = plate_test(law, speed);
  FractureSettings settings;
  settings.force = F_f;
  settings.reference_radius = R;
  settings.residual_fraction = 0.1;
  GranuleFracture fracture(settings, f.particles().radius);
  const double mass = f.particles().mass[0];
  double force_at_fracture = -1;
  for (int k = 0; k < 200000 && f.walls()[1].pressing_displacement() < 0.1 * R; ++k) {
    f.step();
    const double F = f.walls()[1].compressive_force();
    const bool was_intact = f.fractured_count() == 0;
    if (fracture.check(f) > 0) force_at_fracture = F;
    if (!was_intact) {
      EXPECT_LE(F, 0.1 * F_f * (1 + 1e-9)) << "a fractured granule carries at most its residual cap";
    }
  }
  ASSERT_GT(force_at_fracture, 0) << "the granule never broke";
  std::printf("[ plate   ] platen force at fracture / F_f = %.6f\n", force_at_fracture / F_f);
  EXPECT_NEAR(force_at_fracture / F_f, 1.0, 0.02);
  EXPECT_EQ(f.fractured_count(), 1);
  EXPECT_EQ(f.particles().size(), 1u);
  EXPECT_EQ(f.particles().mass[0], mass);
}

// The plate test's Love–Weber stress is diag(0, 0, -3F/(2 pi R^2)), so the
// equivalent plate force of the criterion is F; isotropic stress gives 0.
TEST(StagesFracture, EquivalentPlateForceOfTheLoveWeberStress) {
  const double F = 0.02;
  Eigen::Matrix3d plate = Eigen::Matrix3d::Zero();
  plate(2, 2) = -3 * F / (2 * M_PI * R * R);
  EXPECT_NEAR(equivalent_plate_force(plate, R) / F, 1.0, 1e-12);
  EXPECT_NEAR(equivalent_plate_force(-1e6 * Eigen::Matrix3d::Identity(), R), 0.0, 1e-12);
  // Weibull thresholds: seeded, mean of w = Gamma(1 + 1/m).
  FractureSettings s;
  s.force = 1.0;
  s.reference_radius = R;
  s.weibull_modulus = 3;
  const std::vector<double> radii(20000, R);
  GranuleFracture a(s, radii), b(s, radii);
  double mean = 0;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    EXPECT_EQ(a.threshold(i), b.threshold(i));
    mean += a.threshold(i) / double(radii.size());
  }
  EXPECT_NEAR(mean / std::tgamma(1 + 1.0 / 3), 1.0, 0.01);  // 20000 draws: sigma of the mean ~0.25 %
}

// fracture.from_law_file: the thresholds come from /fracture of the compact's
// tabulated contact_law.h5 (what calibrate writes); refused for an analytic law.
TEST(StagesFracture, ThresholdsFromTheLawFile) {
  const fs::path dir = fresh_dir("law_file");
  fs::create_directories(dir);
  const ContactLaw preset = elastic_plastic_law();
  io::LawFile file;
  file.law_family = "tabulated";
  TableGrid grid;
  grid.points_per_decade = 50;
  file.tables = sample_tables(preset, R, natural_reference_stress(preset), grid);
  file.parameters.names = {"youngs_modulus_Pa"};
  file.parameters.units = {"Pa"};
  file.parameters.values = {1e9};
  file.parameters.standard_errors = {0.0};
  file.parameters.covariance = {0.0};
  file.fracture = {"love_weber", 5.0, 0.02, "N", 1e-4, 1.4};
  io::write_law_file(dir / "contact_law.h5", file);
  const config::Case compact = config::from_string(
      die_compaction_schema(), "", "compact", {"law.family=tabulated", "law.file=" + (dir / "contact_law.h5").string()});
  const config::Case crush = config::from_string(crush_schema(), "", "crush", {"fracture.from_law_file=true"});
  const FractureSettings f = fracture_settings(crush, compact);
  EXPECT_EQ(f.force, 0.02);
  EXPECT_EQ(f.weibull_modulus, 5.0);
  EXPECT_EQ(f.reference_radius, 0.5e-4);
  EXPECT_EQ(f.size_exponent, 1.4);
  const config::Case analytic = config::from_string(die_compaction_schema(), "", "compact", {});
  EXPECT_THROW(fracture_settings(crush, analytic), io::InputError);
  fs::remove_all(dir);
}

// A platen under force control settles on its target load, and its recorded
// displacement is the approach the law needs for that force.
TEST(EngineWalls, ForceControlledPlatenSettlesOnItsTargetLoad) {
  ContactLaw law(ElasticPlasticAdhesiveNormal(testing::example_parameters()), {0.3});
  Engine e = plate_test(law, 0.0);
  const double target = 0.01;  // N
  e.walls()[1].set_force_control(target, 2.0, 0.02);
  for (int k = 0; k < 100000; ++k) e.step();
  const Wall& top = e.walls()[1];
  EXPECT_NEAR(top.compressive_force() / target, 1.0, 1e-4);
  EXPECT_NEAR(e.walls()[0].compressive_force() / target, 1.0, 1e-3);  // the granule is at rest
  EXPECT_LT(top.velocity.norm(), 1e-6);
  // Both contacts carry the target: h_lower + h_upper = the platen travel.
  ContactHistory history;
  ContactKinematics kin;
  double lo = 0, hi = 0.5 * R;
  for (int k = 0; k < 200; ++k) {  // h of the law at F = target (monotonic loading)
    const double mid = 0.5 * (lo + hi);
    history = ContactHistory{};
    kin.approach = mid;
    (law.evaluate(ContactPair::wall(R, e.particles().mass[0], 0.3), kin, history).normal_force < target ? lo : hi) =
        mid;
  }
  EXPECT_NEAR(top.pressing_displacement() / (2 * lo), 1.0, 2e-3);
}

// 120 granules: a compaction small enough for a test, all four stages.
config::Case tiny_compaction(std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(),
                   {"fill.count=120", "die.radius_m=2.8e-4", "fill.settle_min_steps=500", "fill.settle_max_steps=4000",
                    "compact.target_relative_density=0.45", "compact.hold_min_steps=500",
                    "compact.hold_max_steps=2000", "eject.steps=1000", "run.report_every=0", "run.record_every=50"});
  return config::from_string(die_compaction_schema(), "", "test case", overrides);
}

// A run stopped after k steps and resumed gives bitwise the same
// compaction.csv and summary as an uninterrupted run; the stage checkpoints
// written before the stop are left as they were.
TEST(StagesRestart, ResumedCompactionIsBitwiseTheUninterruptedRun) {
  const config::Case c = tiny_compaction({"run.checkpoint_every=1000"});
  const fs::path whole = fresh_dir("whole"), parts = fresh_dir("parts");
  const DieCompactionResult a = run_die_compaction(c, io::OutputDir(whole), "test", false);
  ASSERT_FALSE(a.stopped);
  const long total = a.settle_steps + a.hold_steps;  // into the compact stage's hold at least
  RunControl stop;
  stop.stop_after_steps = total - 700;  // not a multiple of checkpoint_every
  const DieCompactionResult b1 = run_die_compaction(c, io::OutputDir(parts), "test", false, stop);
  ASSERT_TRUE(b1.stopped);
  ASSERT_TRUE(fs::exists(parts / "state" / "fill.ckpt"));
  const std::string fill_state = slurp(parts / "state" / "fill.ckpt");
  const std::string partial_curve = slurp(parts / "compaction.csv");
  RunControl resume;
  resume.resume = true;
  const DieCompactionResult b2 = run_die_compaction(c, io::OutputDir(parts), "test", false, resume);
  ASSERT_FALSE(b2.stopped);
  const std::string curve = slurp(parts / "compaction.csv");
  EXPECT_EQ(curve, slurp(whole / "compaction.csv"));
  EXPECT_EQ(summary_without_wall_time(parts / "summary.json"), summary_without_wall_time(whole / "summary.json"));
  EXPECT_EQ(slurp(parts / "state" / "fill.ckpt"), fill_state) << "an earlier stage's state was rewritten";
  EXPECT_EQ(curve.compare(0, partial_curve.size(), partial_curve), 0) << "the curve before the stop was changed";
  EXPECT_GT(partial_curve.size(), 1000u);
  EXPECT_EQ(b2.eject_intact_bonds, a.eject_intact_bonds);
  fs::remove_all(whole);
  fs::remove_all(parts);
}

// One compaction serves both crush directions: outputs, signs (axial strength
// above diametral, Olsson & Larsson 2015 Fig. 3), mass kept through fracture,
// and a crush stopped and resumed equals the uninterrupted one.
TEST(StagesCrush, AxialAndDiametralCrushOfOneCompact) {
  const fs::path compact = fresh_dir("compact");
  run_die_compaction(tiny_compaction({"compact.target_relative_density=0.5"}), io::OutputDir(compact), "test", false);
  ASSERT_TRUE(fs::exists(compact / "state" / "eject.ckpt"));
  const auto crush_case = [](const std::string& direction, std::vector<std::string> more = {}) {
    more.insert(more.begin(), {"crush.direction=" + direction, "run.report_every=0", "fracture.force_N=0.01", "crush.max_strain=0.12",
                               "crush.platen_speed_m_per_s=0.05"});
    return config::from_string(crush_schema(), "", "test crush", more);
  };
  const fs::path axial = fresh_dir("axial"), diametral = fresh_dir("diametral");
  const CrushResult ax = run_crush(crush_case("axial"), compact, io::OutputDir(axial), "test", false);
  const CrushResult di = run_crush(crush_case("diametral"), compact, io::OutputDir(diametral), "test", false);
  EXPECT_TRUE(fs::exists(axial / "crush_axial.csv"));
  EXPECT_TRUE(fs::exists(diametral / "crush_diametral.csv"));
  EXPECT_TRUE(fs::exists(axial / "summary.json"));
  for (const CrushResult* r : {&ax, &di}) {
    SCOPED_TRACE(r->direction);
    EXPECT_GT(r->peak_force, 0);

    EXPECT_EQ(r->mass_before, r->mass_after);
    EXPECT_LT(r->loose_granules, 12);
  }
  EXPECT_NEAR(ax.strength, 4 * ax.peak_force / (M_PI * ax.specimen_diameter * ax.specimen_diameter), 1e-9 * ax.strength);
  EXPECT_NEAR(di.strength, 2 * di.peak_force / (M_PI * di.specimen_diameter * di.specimen_height), 1e-9 * di.strength);
  EXPECT_GT(ax.strength, di.strength);

  // Stopped and resumed: the same curve.
  const fs::path parts = fresh_dir("axial_parts");
  RunControl stop;
  stop.stop_after_steps = 3000;
  const config::Case c = crush_case("axial", {"run.checkpoint_every=1000"});
  ASSERT_TRUE(run_crush(c, compact, io::OutputDir(parts), "test", false, stop).stopped);
  RunControl resume;
  resume.resume = true;
  run_crush(c, compact, io::OutputDir(parts), "test", false, resume);
  EXPECT_EQ(slurp(parts / "crush_axial.csv"), slurp(axial / "crush_axial.csv"));
  for (const fs::path& d : {compact, axial, diametral, parts}) fs::remove_all(d);
}

}  // namespace
}  // namespace greenbody::dem
