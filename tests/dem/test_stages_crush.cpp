// Particle fracture, force-controlled walls, checkpoints/resume and the crush
// of a saved compact (issue 6, points 2, 3, 4 and 6).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/case_file.h"
#include "dem/engine/engine.h"
#include "dem/law/law_case.h"
#include "dem/law/law_tester.h"
#include "dem/stages/crush.h"
#include "dem/stages/die_compaction.h"
#include "dem/stages/fracture.h"
#include "dem/stages/stage_common.h"
#include "common/law_file.h"
#include "dem/law/sampling.h"
#include "law_fixtures.h"
#include "plate_fixture.h"
#include "stage_files.h"

namespace greenbody::dem {
namespace {

namespace fs = std::filesystem;
using testing::elastic_plastic_law;
using testing::plate_test;
using testing::R;

constexpr double granule_density = 6936.0;  // kg/m^3

using testing::slurp;
fs::path fresh_dir(const std::string& name) { return testing::fresh_dir("crush", name); }

// summary.json without its wall time (the only line a rerun may change).
std::string summary_without_wall_time(const fs::path& file) {
  std::istringstream in(slurp(file));
  std::string line, kept;
  while (std::getline(in, line))
    // The wall time and the team sizes it chose are the process's, not the run's.
    if (line.find("wall_time_s") == std::string::npos && line.find("\"team_") == std::string::npos)
      kept += line + "\n";
  return kept;
}

// Three granules stacked between two platens (a force chain): with
// Weibull-distributed thresholds the weakest granule fractures when the chain
// force reaches its own fracture force, and from then on the whole chain
// carries no more than that granule's residual cap; the other two stay intact,
// and no granule or mass is lost (README "Particle fracture").
TEST(StagesFracture, FracturedGranuleInAChainCarriesAtMostItsCap) {
  // Damped (restitution 0.3), so the end granules, suddenly unloaded to the
  // cap, stop ringing between the platen and the fractured granule.
  const ContactLaw law(ElasticPlasticAdhesiveNormal(testing::example_parameters()), {0.3});
  const auto chain = [&] {
    Particles p;
    for (int k = 0; k < 3; ++k) p.add(Vec3(0, 0, (2 * k + 1) * R), R, granule_density);
    std::vector<Wall> walls{Wall::plane("lower", Vec3::Zero(), Vec3::UnitZ(), 0.3),
                            Wall::plane("upper", Vec3(0, 0, 6 * R), -Vec3::UnitZ(), 0.3)};
    for (Wall& w : walls) w.velocity = 0.5 * 0.01 * w.normal;  // 0.01 m/s closure: quasi-static
    EngineSettings s;
    s.skin = 0.2 * R;
    s.time_step = 1e-8;
    s.particle_friction = 0.3;
    Engine e(law, std::move(p), std::move(walls), s);
    e.setup();
    e.set_time_step(0.2 * e.time_step_limits().rayleigh_time);
    return e;
  };
  const auto closure = [](const Engine& e) {
    return e.walls()[0].pressing_displacement() + e.walls()[1].pressing_displacement();
  };
  // The chain force at a closure of 0.3 R without fracture.
  Engine intact = chain();
  while (closure(intact) < 0.3 * R) intact.step();
  const double F_max = intact.walls()[1].compressive_force();
  ASSERT_GT(F_max, 0);

  Engine e = chain();
  FractureSettings settings;
  settings.reference_radius = R;
  settings.weibull_modulus = 5;
  settings.seed = 3;
  settings.residual_fraction = 0.1;
  settings.force = 1.0;
  const double w_min = [&] {
    const std::vector<double> unit = draw_fracture_forces(settings, e.particles().radius);
    return std::min({unit[0], unit[1], unit[2]});
  }();
  settings.force = 0.5 * F_max / w_min;  // the weakest granule breaks at half of F_max
  GranuleFracture fracture(settings, e.particles().radius, law);
  std::size_t weakest = 0;
  for (std::size_t i = 1; i < 3; ++i)
    if (fracture.threshold(i) < fracture.threshold(weakest)) weakest = i;
  const double F_f = fracture.plate_test_force(weakest), cap = settings.residual_fraction * F_f;
  ASSERT_NEAR(F_f / (0.5 * F_max), 1.0, 1e-12);
  double mass = 0;
  for (const double m : e.particles().mass) mass += m;
  double force_at_fracture = -1, largest_after = 0;
  long steps_after = 0;
  std::vector<double> platen_after;
  while (closure(e) < 0.3 * R) {
    e.step();
    const double F = std::max(e.walls()[0].compressive_force(), e.walls()[1].compressive_force());
    const bool was_intact = e.fractured_count() == 0;
    if (fracture.check(e) > 0 && was_intact) force_at_fracture = F;
    if (!was_intact) {
      platen_after.push_back(F);
      ++steps_after;
      // Every contact force of the fractured granule is within its cap.
      for (std::size_t j = 0; j < 3; ++j) {
        if (j == weakest) continue;
        EXPECT_LE(e.pair_force(weakest, j).norm(), cap * (1 + 1e-9));
      }
    }
  }
  // Once the end granules have settled on the capped chain (the last half of
  // the run after the fracture), the platens carry no more than the cap.
  for (std::size_t k = platen_after.size() / 2; k < platen_after.size(); ++k)
    largest_after = std::max(largest_after, platen_after[k]);
  std::printf("[ chain   ] weakest granule %zu: chain force at fracture / F_f = %.6f; afterwards (%ld steps) "
              "largest platen force over the last half / cap = %.6f; fractured %ld\n",
              weakest, force_at_fracture / F_f, steps_after, largest_after / cap, e.fractured_count());
  ASSERT_GT(force_at_fracture, 0) << "no granule fractured";
  EXPECT_NEAR(force_at_fracture / F_f, 1.0, 0.02);
  EXPECT_TRUE(e.fractured(weakest));
  EXPECT_EQ(e.fractured_count(), 1) << "the capped chain must not load the stronger granules to fracture";
  EXPECT_GT(steps_after, 1000);
  EXPECT_LE(largest_after, cap * (1 + 1e-3)) << "the chain passes through the fractured granule";
  EXPECT_GT(largest_after, 0.5 * cap) << "the fragments still carry load";
  EXPECT_EQ(e.particles().size(), 3u);
  double mass_after = 0;
  for (const double m : e.particles().mass) mass_after += m;
  EXPECT_EQ(mass_after, mass);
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
  const std::vector<double> a = draw_fracture_forces(s, radii), b = draw_fracture_forces(s, radii);
  double mean = 0;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    EXPECT_EQ(a[i], b[i]);
    mean += a[i] / double(radii.size());
  }
  EXPECT_NEAR(mean / std::tgamma(1 + 1.0 / 3), 1.0, 0.01);  // 20000 draws: sigma of the mean ~0.25 %
}

// fracture.from_law_file: the thresholds come from /fracture of the compact's
// tabulated contact_law.h5 (what calibrate writes); refused for an analytic law.
TEST(StagesFracture, ThresholdsFromTheLawFile) {
  const fs::path dir = fresh_dir("law_file");
  fs::create_directories(dir);
  io::LawFile file = testing::sampled_law_file(elastic_plastic_law(), R, 50);
  file.fracture = {fracture_criterion_name, 5.0, 0.02, "N", 1e-4, 1.4};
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
  // Stopped again inside the force-controlled release of the die (eject) and
  // resumed: the same run.
  const std::string summary = slurp(whole / "summary.json");
  const auto at = summary.find("\"steps\": ");
  ASSERT_NE(at, std::string::npos);
  const long steps = std::stol(summary.substr(at + 9));
  const fs::path late = fresh_dir("late");
  // The eject ends with eject.steps = 1000 of relaxation; before it, the settle.
  ASSERT_GT(a.eject_settle_steps, 100);
  stop.stop_after_steps = steps - 1000 - a.eject_settle_steps / 2;
  ASSERT_TRUE(run_die_compaction(c, io::OutputDir(late), "test", false, stop).stopped);
  const DieCompactionResult c2 = run_die_compaction(c, io::OutputDir(late), "test", false, resume);
  ASSERT_FALSE(c2.stopped);
  EXPECT_EQ(slurp(late / "compaction.csv"), slurp(whole / "compaction.csv"));
  EXPECT_EQ(summary_without_wall_time(late / "summary.json"), summary_without_wall_time(whole / "summary.json"));
  fs::remove_all(late);
  fs::remove_all(whole);
  fs::remove_all(parts);
}

// One compaction serves both crush directions: outputs, signs (axial strength
// above diametral, Olsson & Larsson 2015 Fig. 3), mass kept through fracture,
// and a crush stopped and resumed equals the uninterrupted one.
// The 120-granule compact at D = 0.5 that the crush tests share (made once
// per test process, removed at its exit).
const fs::path& tiny_compact() {
  struct Compact {
    fs::path dir = fresh_dir("compact");
    Compact() {
      run_die_compaction(tiny_compaction({"compact.target_relative_density=0.5"}), io::OutputDir(dir), "test", false);
    }
    ~Compact() { fs::remove_all(dir); }
  };
  static const Compact compact;
  return compact.dir;
}

config::Case crush_case(const std::string& direction, std::vector<std::string> more = {}) {
  more.insert(more.begin(), {"crush.direction=" + direction, "run.report_every=0", "fracture.force_N=0.01",
                             "crush.max_strain=0.12", "crush.platen_speed_m_per_s=0.05"});
  return config::from_string(crush_schema(), "", "test crush", more);
}

TEST(StagesCrush, AxialAndDiametralCrushOfOneCompact) {
  const fs::path& compact = tiny_compact();
  ASSERT_TRUE(fs::exists(compact / "state" / "eject.ckpt"));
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
  for (const fs::path& d : {axial, diametral, parts}) fs::remove_all(d);
}

// A copy of the compact at `dir` with granules `moved` put at `where` (their
// histories go with them; the test moves unbonded granules only).
fs::path compact_with_moved_granules(const fs::path& compact, const std::string& name,
                                     const std::vector<std::size_t>& moved, const std::vector<Vec3>& where) {
  const fs::path dir = fresh_dir(name);
  fs::copy(compact, dir, fs::copy_options::recursive);
  const config::Case c = tiny_compaction({"compact.target_relative_density=0.5"});
  Engine e(make_contact_law(c), Particles{}, std::vector<Wall>{}, die_engine_settings(c, 1e-30, Vec3::Zero()));
  const fs::path state = dir / "state" / "eject.ckpt";
  const stages::CheckpointHeader h = stages::read_checkpoint(state, {"compact", "", "", {}, {}}, nullptr, nullptr, &e);
  for (std::size_t k = 0; k < moved.size(); ++k) e.particles().position[moved[k]] = where[k];
  e.replace_walls(std::vector<Wall>(e.walls()));  // rebuilds the lists for the new positions
  const stages::CurveTable no_rows({"t"}, "");
  stages::write_checkpoint(state, h, [](binary::Writer*, binary::Reader*) {}, no_rows, e);
  return dir;
}

// A granule tower standing on the top face of a compact (the D = 0.55 compact
// of the quick example had one: 3 granules up to 0.19 mm above it; there the
// run stopped at max_strain before the second platen was seated, peak 0). The
// platen meets the tower first and pushes it in; the strain counts from the
// bulk end face, so the crush runs as far into the bulk as without the tower.
// Two unbonded granules (rattlers: moving them changes no bond) are stacked on
// the highest granule of the top face; the reference compact has the same two
// granules moved far off (left out as loose). Same bulk, same holes: the
// detected bulk faces must agree to rounding, the tower is counted, and the
// peak must be reached (past it, not at max_strain; before the fix the run
// stopped at max_strain before the top platen reached the bulk, peak 0) and
// agree with the reference within the scatter of this 120-granule peak (see
// the assertion). max_strain 0.4: both runs reach their peak.
TEST(StagesCrush, ProtrudingTowerIsPushedInAndTheStrainCountsFromTheBulkFace) {
  const fs::path& compact = tiny_compact();
  const config::Case c = tiny_compaction({"compact.target_relative_density=0.5"});
  Engine e(make_contact_law(c), Particles{}, std::vector<Wall>{}, die_engine_settings(c, 1e-30, Vec3::Zero()));
  stages::read_checkpoint(compact / "state" / "eject.ckpt", {"compact", "", "", {}, {}}, nullptr, nullptr, &e);
  const Particles& P = e.particles();
  const ContactLists& L = e.lists();
  std::vector<int> bonds(P.size(), 0);
  for (std::size_t i = 0; i < P.size(); ++i)
    for (auto k = L.pair_begin(i); k < L.pair_end(i); ++k)
      if (L.pair_history(k).bond == BondState::intact) ++bonds[i], ++bonds[L.partner(k)];
  std::size_t top = 0;
  std::vector<std::size_t> unbonded;
  for (std::size_t i = 0; i < P.size(); ++i) {
    // The highest bonded granule (a loose one may float anywhere).
    if (bonds[i] > 0 && (bonds[top] == 0 || P.position[i].z() + P.radius[i] > P.position[top].z() + P.radius[top]))
      top = i;
    if (bonds[i] == 0) unbonded.push_back(i);
  }
  ASSERT_GT(bonds[top], 0);
  ASSERT_GE(unbonded.size(), 2u) << "no two unbonded granules to make a tower of";
  const std::vector<std::size_t> moved{unbonded[0], unbonded[1]};
  // Stacked on `top`, touching (the cluster sees them) with no force to speak of.
  const double touch = 1 - 1e-9;
  const Vec3 first = P.position[top] + Vec3(0, 0, (P.radius[top] + P.radius[moved[0]]) * touch);
  const Vec3 second = first + Vec3(0, 0, (P.radius[moved[0]] + P.radius[moved[1]]) * touch);
  const Vec3 far_off(0, 0, P.position[top].z() + 100 * R);
  const fs::path with_tower = compact_with_moved_granules(compact, "tower", moved, {first, second});
  const fs::path without = compact_with_moved_granules(compact, "no_tower", moved, {far_off, far_off + Vec3(10 * R, 0, 0)});
  const fs::path a = fresh_dir("crush_tower"), b = fresh_dir("crush_no_tower");
  const config::Case crush = crush_case("axial", {"crush.max_strain=0.4"});
  const CrushResult t = run_crush(crush, with_tower, io::OutputDir(a), "test", false);
  const CrushResult r = run_crush(crush, without, io::OutputDir(b), "test", false);
  const double height = 2 * (P.radius[moved[0]] + P.radius[moved[1]]);  // tower top above the top granule's
  std::printf("[ tower   ] H %.4g m, tower of 2 on granule %zu: protruding %ld vs %ld, bulk reached at closure %.4g vs %.4g m "
              "(tower %.4g m), peak %.5g vs %.5g N (%+.1f %%) at %.4g vs %.4g m, max strain %d vs %d, loose %ld vs "
              "%ld\n",
              t.specimen_height, top, t.protruding_granules, r.protruding_granules, t.bulk_contact_displacement,
              r.bulk_contact_displacement, height, t.peak_force, r.peak_force, 100 * (t.peak_force / r.peak_force - 1),
              t.peak_displacement, r.peak_displacement, t.reached_max_strain, r.reached_max_strain, t.loose_granules,
              r.loose_granules);
  EXPECT_EQ(t.loose_granules + 2, r.loose_granules) << "the tower belongs to the specimen";
  EXPECT_EQ(t.protruding_granules, r.protruding_granules + 2);
  // The tower top stands `height` above the top granule's top, so the top
  // platen reaches the bulk face that much later.
  EXPECT_NEAR(t.bulk_contact_displacement - r.bulk_contact_displacement, height, 1e-6 * R);
  EXPECT_GT(t.peak_force, 0);
  EXPECT_GT(t.peak_displacement, t.bulk_contact_displacement) << "the peak of the crush, not of the tower";
  // The same crush of the same bulk: the peak at the same closure past the
  // bulk faces, of the same size within the scatter of a paired peak at
  // 0.05 m/s (README "Die compaction", paired ensemble: peak ratios of one
  // compact crushed twice at settings a factor 2 apart spread over 1.0-2.6 at
  // N = 300; the tower pushed in changes the top face, so the two runs here
  // are such a pair). Measured -4.8 % on the compact of the constant-speed
  // unload, +30 % on that of the force-controlled one, -35 % after the
  // engine's order of summation changed (session 9); asserted: within 50 %
  // (a peak of the tower alone, or none, is far outside). The closure of the
  // peak past the bulk face moved by 0.07 R, then by 0.43 R with that
  // rounding change alone (the peak of a 120-granule crush is one of a few
  // near-equal maxima): asserted within 0.6 R.
  EXPECT_NEAR(t.peak_displacement - t.bulk_contact_displacement, r.peak_displacement - r.bulk_contact_displacement,
              0.6 * R);
  EXPECT_NEAR(t.peak_force / r.peak_force, 1.0, 0.5);
  EXPECT_FALSE(t.reached_max_strain) << "stopped past the peak, not at max_strain";
  EXPECT_FALSE(r.reached_max_strain);
  for (const fs::path& d : {with_tower, without, a, b}) fs::remove_all(d);
}

// Granules that fracture in a crush (threshold low enough that many do) are
// all still there with all their mass, and the summary counts them.
TEST(StagesCrush, FractureInACrushKeepsEveryGranuleAndItsMass) {
  const fs::path dir = fresh_dir("fracturing");
  const CrushResult r = run_crush(crush_case("axial", {"fracture.force_N=0.0005"}), tiny_compact(),
                                  io::OutputDir(dir), "test", false);
  std::printf("[ fracture ] %ld of %ld granules fractured (largest F_eq/F_f %.3f), mass %.17g -> %.17g kg, peak "
              "%.4g N\n",
              r.fractured_granules, r.particles, r.largest_fracture_load_ratio, r.mass_before, r.mass_after,
              r.peak_force);
  EXPECT_GE(r.fractured_granules, 5);
  EXPECT_GE(r.largest_fracture_load_ratio, 1.0);
  EXPECT_EQ(r.particles_after, r.particles);
  EXPECT_EQ(r.mass_after, r.mass_before);
  EXPECT_GT(r.mass_before, 0);
  const std::string summary = slurp(dir / "summary.json");
  EXPECT_NE(summary.find("\"fractured_granules\": " + std::to_string(r.fractured_granules)), std::string::npos);
  fs::remove_all(dir);
}

// A crush killed after its last checkpoint and resumed from it leaves every
// output written before the kill exactly once: the VTU files of the steps
// after the checkpoint are written again (same names, same bytes), the .pvd
// lists each step once, and the curve has neither lost nor repeated rows.
TEST(StagesRestart, KilledCrushResumedKeepsEachEarlierOutputOnce) {
  const config::Case c = crush_case("axial", {"run.checkpoint_every=2000", "run.vtu_every=500"});
  const fs::path whole = fresh_dir("vtu_whole"), killed = fresh_dir("vtu_killed");
  const CrushResult w = run_crush(c, tiny_compact(), io::OutputDir(whole), "test", false);
  ASSERT_GT(w.steps, 3500);
  // The VTU files by name; the crush's engine continues the compact's step
  // count, so the first one (crush step 500) gives the offset.
  const auto vtu_files = [](const fs::path& dir) {
    std::map<std::string, std::string> files;
    for (const auto& f : fs::directory_iterator(dir / "vtu")) files[f.path().filename().string()] = slurp(f.path());
    return files;
  };
  const auto reference = vtu_files(whole);
  long first = -1;
  for (const auto& [name, bytes] : reference)
    if (name.rfind("particles_crush_", 0) == 0) {
      const long n = std::stol(name.substr(16, name.size() - 16 - 4));
      first = first < 0 ? n : std::min(first, n);
    }
  ASSERT_GT(first, 500);
  const long offset = first - 500;
  // Stop at crush step 2000 (a periodic checkpoint) and keep that checkpoint;
  // run on to 3300 (VTU at 2500 and 3000 written, the curve rewritten) and put
  // the kept checkpoint back: what a kill at step 3300 leaves behind (and the
  // newer curve and VTU files still on disk).
  RunControl stop;
  stop.stop_after_steps = offset + 2000;
  ASSERT_TRUE(run_crush(c, tiny_compact(), io::OutputDir(killed), "test", false, stop).stopped);
  const std::string kept = slurp(killed / "state" / "last.ckpt");
  RunControl resume_and_stop;
  resume_and_stop.resume = true;
  resume_and_stop.stop_after_steps = offset + 3300;
  ASSERT_TRUE(run_crush(c, tiny_compact(), io::OutputDir(killed), "test", false, resume_and_stop).stopped);
  EXPECT_TRUE(fs::exists(killed / "vtu" / ("particles_crush_" + std::to_string(offset + 3000) + ".vtu")));
  {
    std::ofstream out(killed / "state" / "last.ckpt", std::ios::binary | std::ios::trunc);
    out << kept;
  }
  RunControl resume;
  resume.resume = true;
  const CrushResult k = run_crush(c, tiny_compact(), io::OutputDir(killed), "test", false, resume);
  EXPECT_FALSE(k.stopped);
  EXPECT_EQ(k.peak_force, w.peak_force);
  EXPECT_EQ(slurp(killed / "crush_axial.csv"), slurp(whole / "crush_axial.csv")) << "rows lost or repeated";
  EXPECT_EQ(slurp(killed / "particles.pvd"), slurp(whole / "particles.pvd"));
  EXPECT_EQ(slurp(killed / "contacts.pvd"), slurp(whole / "contacts.pvd"));
  const auto after = vtu_files(killed);
  EXPECT_EQ(after.size(), reference.size());
  for (const auto& [name, bytes] : reference) {
    const auto it = after.find(name);
    ASSERT_NE(it, after.end()) << name << " lost";
    EXPECT_EQ(it->second, bytes) << name << " differs";
  }
  std::printf("[ restart ] %zu VTU files, %zu-byte curve: identical after a kill at crush step 3300 and a resume "
              "from step 2000\n",
              reference.size(), slurp(whole / "crush_axial.csv").size());
  fs::remove_all(whole);
  fs::remove_all(killed);
}

}  // namespace
}  // namespace greenbody::dem
