// The engine's contact machinery (issue 6): the engine gives the law tester's
// numbers for the same history (particle pair and wall), the minimum image of
// the periodic box, the cell list against brute force at a size ratio of 3,
// contact histories surviving list rebuilds, and the stable-step refusal.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <set>
#include <utility>

#include "dem/law/law_tester.h"
#include "test_engine_fixtures.h"

namespace greenbody::dem {
namespace {
using namespace testing;

// The default program of greenbody-dem law-test: every branch of the
// elastic-plastic adhesive law, shear back and forth until sliding.
LoadProgram every_branch_program(double step_time) {
  LoadProgram prog;
  for (const double x : {0.0, 0.1, 0.07, 0.2, 0.14, 0.19, 0.19, 0.19, 0.14}) prog.approach.push_back(x * R);
  for (const double x : {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02, -0.01, -0.01}) prog.tangential_displacement.push_back(x * R);
  prog.steps_per_segment = 100;
  prog.step_time = step_time;
  return prog;
}

// Drives the engine's contact (particle 0 against particle 1 or wall 0) through
// the program's h and u_t: positions set h exactly along z, the normal
// velocity gives dh/dt, and a spin omega_y of particle 0 gives the tangential
// slip (the rotation term of the kinematics), so the contact normal never turns.
void expect_engine_equals_law_tester(const ContactLaw& law, bool wall) {
  const double dt = 1e-7;
  const LoadProgram prog = every_branch_program(dt);
  const double friction = 0.4;
  const double m = 4.0 / 3.0 * M_PI * R * R * R * density;  // the engine's granule (damping sees m*)
  const ContactPair pair = wall ? ContactPair::wall(R, m, friction, false)
                                : ContactPair::particles(R, R, m, m, friction, true);
  const auto records = run_law_test(law, pair, prog);

  Particles p;
  p.add(Vec3(0, 0, wall ? R : 2 * R), R, density);
  if (!wall) p.add(Vec3::Zero(), R, density);
  std::vector<Wall> walls;
  if (wall) walls.push_back(Wall::plane("platen", Vec3::Zero(), Vec3::UnitZ(), friction));
  EngineSettings s;
  s.time_step = dt;
  s.skin = 0.3 * R;
  s.particle_friction = friction;
  s.particle_bonding = true;
  Engine engine(law, std::move(p), std::move(walls), s);
  engine.setup();
  ASSERT_EQ(engine.particles().mass[0], m);

  double h_previous = records[0].approach, u_previous = records[0].tangential_displacement;
  for (std::size_t n = 1; n < records.size(); ++n) {
    const double h = records[n].approach, du = records[n].tangential_displacement - u_previous;
    Particles& P = engine.particles();
    P.position[0] = Vec3(0, 0, (wall ? R : 2 * R) - h);
    P.velocity[0] = Vec3(0, 0, -(h - h_previous) / dt);
    const double arm = wall ? R - h : R - 0.5 * h;  // the engine's arm of body 1
    P.angular_velocity[0] = Vec3(0, -du / (dt * arm), 0);
    engine.compute_forces(dt);
    const Vec3 F = wall ? engine.wall_contact_force(0, 0) : engine.pair_force(0, 1);
    const ContactResponse& r = records[n].response;
    const double scale = std::max(1e-12, std::abs(r.normal_force));
    ASSERT_NEAR(F.z(), r.normal_force, 1e-9 * scale) << "step " << n << " branch " << branch_name(r.branch);
    ASSERT_NEAR(F.x(), r.tangential_force.x(), 1e-9 * scale) << "step " << n;
    h_previous = h;
    u_previous = records[n].tangential_displacement;
  }
  // The program ended bonded-broken and sliding; the engine's history agrees.
  const ContactHistory* history = wall ? engine.wall_history(0, 0) : engine.pair_history(0, 1);
  ASSERT_NE(history, nullptr);
  EXPECT_EQ(history->bond, records.back().bond);
  EXPECT_NEAR(history->h_max, records.back().h_max, 1e-12 * R);
}

TEST(EngineContacts, PairForceEqualsLawTester) {
  expect_engine_equals_law_tester(elastic_plastic_law(), false);
  expect_engine_equals_law_tester(ContactLaw(ElasticPlasticAdhesiveNormal(example_parameters()), {0.6}), false);
  expect_engine_equals_law_tester(hertz_law(0.5), false);
}

TEST(EngineContacts, WallForceEqualsLawTester) {
  expect_engine_equals_law_tester(elastic_plastic_law(), true);
  expect_engine_equals_law_tester(hertz_law(0.5), true);
}

TEST(EngineContacts, TabulatedLawRunsThroughTheSamePath) {
  expect_engine_equals_law_tester(tabulated_from(elastic_plastic_law()), false);
}

// A pair overlapping across a periodic boundary (x, y, and the xy corner)
// feels the same force as the same pair in the middle of the box.
TEST(EngineContacts, PeriodicMinimumImage) {
  const double L = 20 * R;
  const Vec3 offset(1.3 * R, -0.9 * R, 1.2 * R);  // |offset| = 1.98 R: overlap 0.02 R
  const auto force_between = [&](const Vec3& a) {
    Particles p;
    p.add(a, R, density);
    Vec3 b = a + offset;
    p.add(b, R, density);
    EngineSettings s;
    s.time_step = 1e-8;
    s.skin = 0.2 * R;
    s.box = PeriodicBox::periodic_xy(L, L);
    Engine engine(hertz_law(), std::move(p), {}, s);
    engine.setup();  // wraps b back into the box
    return std::pair(engine.pair_force(0, 1), engine.particles().force[1]);
  };
  const auto [centre, centre_total] = force_between(Vec3(0.5 * L, 0.5 * L, 5 * R));
  ASSERT_GT(centre.norm(), 0);
  EXPECT_NEAR(centre.normalized().dot(-offset.normalized()), 1.0, 1e-12);
  for (const Vec3& a : {Vec3(L - 0.5 * R, 0.5 * L, 5 * R), Vec3(0.5 * L, L - 0.1 * R, 5 * R),
                        Vec3(L - 0.2 * R, L - 0.3 * R, 5 * R)}) {
    const auto [across, total] = force_between(a);
    EXPECT_LT((across - centre).norm(), 1e-9 * centre.norm()) << a.transpose();
    EXPECT_LT((total + across).norm(), 1e-12 * centre.norm());
  }
}

// The Verlet list holds exactly the pairs within R_i + R_j + skin, radii R and
// 3R mixed, in a periodic box (brute force over all pairs with the minimum image).
TEST(EngineContacts, CellListFindsEveryPairAtSizeRatioThree) {
  const double L = 24 * R, H = 40 * R, skin = 0.2 * R;
  Particles p = random_gas(150, L, H, 0.0, 7);
  // Squeeze them so that many pairs overlap or nearly touch.
  for (auto& x : p.position) x.z() *= 0.5;
  ContactLists lists;
  const PeriodicBox box = PeriodicBox::periodic_xy(L, L);
  lists.build(p, {}, box, skin);
  std::set<std::pair<std::size_t, std::size_t>> expected, found;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if (box.minimum_image(p.position[i] - p.position[j]).norm() < p.radius[i] + p.radius[j] + skin)
        expected.insert({i, j});
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (auto k = lists.pair_begin(i); k < lists.pair_end(i); ++k) {
      found.insert({i, lists.partner(k)});
      if (k > lists.pair_begin(i)) {
        EXPECT_LT(lists.partner(k - 1), lists.partner(k)) << "rows are sorted";
      }
    }
  }
  EXPECT_GT(expected.size(), 50u);
  EXPECT_EQ(found, expected);
  // The transposed index lists every entry once, under its second body.
  std::size_t transposed = 0;
  for (std::size_t j = 0; j < p.size(); ++j)
    for (auto s = lists.second_begin(j); s < lists.second_end(j); ++s, ++transposed)
      EXPECT_EQ(lists.partner(lists.second_entry(s)), j);
  EXPECT_EQ(transposed, lists.pair_entries());
}

// Every stage of a build runs on the OpenMP team in fixed blocks (cell fill
// and transposed index by stable counting sorts, row offsets by running sums,
// rows and history merge per row; contact_lists.cpp): one thread and teams of
// two and three (uneven blocks, granules in random order, not cell order) give
// the same rows, the same transposed index (ascending entry under each second
// body), the same wall rows, and a rebuild after a move carries each pair's and
// each wall contact's history to it and starts the new candidates afresh.
TEST(EngineContacts, ListsAndCarriedHistoriesAreTheSameForAnyTeam) {
  const double L = 32 * R, H = 40 * R, skin = 0.2 * R;
  Particles p = random_gas(200, L, H, 0.0, 11);
  for (auto& x : p.position) x.z() *= 0.4;
  const PeriodicBox box = PeriodicBox::periodic_xy(L, L);
  const std::vector<Wall> walls{Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), 0.0)};
  const auto mark = [](std::size_t i, std::size_t j) { return static_cast<double>(1000 * i + j + 1); };
  Particles moved = p;
  for (std::size_t i = 0; i < moved.size(); ++i) moved.position[i].z() += 0.3 * R * std::sin(static_cast<double>(i));
  const int saved = omp_get_max_threads();
  std::set<std::pair<std::size_t, std::size_t>> first_pairs;
  const auto build_twice = [&](int threads) {
    omp_set_num_threads(threads);
    ContactLists lists;
    lists.build(p, walls, box, skin, threads > 1);
    first_pairs.clear();
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (auto k = lists.pair_begin(i); k < lists.pair_end(i); ++k) {
        lists.pair_state(k).h_max = mark(i, lists.partner(k));
        first_pairs.insert({i, lists.partner(k)});
      }
      for (auto q = lists.wall_begin(i); q < lists.wall_end(i); ++q) lists.wall_state(q).h_max = mark(i, 999);
    }
    lists.build(moved, walls, box, skin, threads > 1);
    return lists;
  };
  const ContactLists one = build_twice(1);
  // The carried histories (one thread): a pair listed before has its mark, a new one none.
  std::size_t carried = 0, fresh = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (auto k = one.pair_begin(i); k < one.pair_end(i); ++k) {
      const bool before = first_pairs.count({i, one.partner(k)}) > 0;
      EXPECT_EQ(one.pair_state(k).h_max, before ? mark(i, one.partner(k)) : 0.0) << i << " " << one.partner(k);
      ++(before ? carried : fresh);
    }
  EXPECT_GT(carried, 100u);
  EXPECT_GE(fresh, 3u);  // 5 with this seed
  for (std::size_t j = 0; j < p.size(); ++j)
    for (auto s = one.second_begin(j); s + 1 < one.second_end(j); ++s)
      EXPECT_LT(one.second_entry(s), one.second_entry(s + 1)) << "the transposed row of " << j << " ascends";
  EXPECT_GT(one.wall_entries(), 10u);
  for (const int threads : {2, 3}) {
    const ContactLists team = build_twice(threads);
    ASSERT_EQ(team.pair_entries(), one.pair_entries()) << threads << " threads";
    ASSERT_EQ(team.wall_entries(), one.wall_entries()) << threads << " threads";
    std::size_t differ = 0;
    for (std::size_t i = 0; i <= p.size(); ++i) {
      differ += (&team.pair_begin_ref())[i] != (&one.pair_begin_ref())[i];
      differ += (&team.second_begin_ref())[i] != (&one.second_begin_ref())[i];
      differ += (&team.wall_begin_ref())[i] != (&one.wall_begin_ref())[i];
    }
    for (ContactLists::Index k = 0; k < one.pair_entries(); ++k)
      differ += team.partner(k) != one.partner(k) || team.pair_state(k).h_max != one.pair_state(k).h_max ||
                team.second_entry(k) != one.second_entry(k);
    for (ContactLists::Index q = 0; q < one.wall_entries(); ++q)
      differ += team.wall_of(q) != one.wall_of(q) || team.wall_state(q).h_max != one.wall_state(q).h_max;
    EXPECT_EQ(differ, 0u) << threads << " threads";
  }
  omp_set_num_threads(saved);
}

// A loaded tangential spring is carried through an explicit rebuild unchanged,
// and through rebuilds in which other pairs enter and leave the list.
TEST(EngineContacts, HistorySurvivesRebuilds) {
  // Two granules stacked between a floor and a ceiling (each contact pressed
  // by 0.01 R), the upper one sliding; a third flies past close enough to
  // enter and leave the list, forcing rebuilds every few steps.
  Particles p;
  p.add(Vec3(0, 0, 2.98 * R), R, density, Vec3(0.01, 0, 0));
  p.add(Vec3(0, 0, 0.99 * R), R, density);
  p.add(Vec3(10 * R, 2.1 * R, 2.98 * R), R, density, Vec3(-50, 0, 0));
  std::vector<Wall> walls{Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), 0.0),
                          Wall::plane("ceiling", Vec3(0, 0, 3.97 * R), -Vec3::UnitZ(), 0.0)};
  EngineSettings s;
  s.time_step = 1e-8;
  s.skin = 0.2 * R;
  s.particle_friction = 0.5;
  Engine engine(elastic_plastic_law(), std::move(p), std::move(walls), s);
  engine.setup();
  engine.run(20);
  ASSERT_NE(engine.pair_history(0, 1), nullptr);
  const ContactHistory before = *engine.pair_history(0, 1);
  ASSERT_GT(before.tangential_force.norm(), 0);
  ASSERT_GT(before.h_max, 0);
  engine.rebuild_lists();
  ASSERT_NE(engine.pair_history(0, 1), nullptr);
  const ContactHistory after = *engine.pair_history(0, 1);
  EXPECT_EQ(after.tangential_force, before.tangential_force);
  EXPECT_EQ(after.h_max, before.h_max);
  EXPECT_EQ(after.tangential_stiffness, before.tangential_stiffness);
  EXPECT_EQ(after.unloading.force_max, before.unloading.force_max);

  // On through many rebuilds while the flyer enters and leaves the list.
  const long rebuilds = engine.rebuilds();
  bool flyer_listed = false;
  for (int n = 0; n < 2000; ++n) {
    engine.step();
    flyer_listed = flyer_listed || engine.lists().find_pair(0, 2) >= 0;
  }
  EXPECT_TRUE(flyer_listed);
  EXPECT_GT(engine.rebuilds(), rebuilds + 50);
  ASSERT_NE(engine.pair_history(0, 1), nullptr);
  EXPECT_GT(engine.pair_history(0, 1)->h_max, 0);
  EXPECT_GT(engine.pair_history(0, 1)->tangential_force.norm(), 0);
}

// A bond that opens wider than the skin is the law's to break: the lists keep
// the pair (and its history) through rebuilds while the bond holds.
TEST(EngineContacts, BondedPairStaysListedBeyondTheSkin) {
  ElasticPlasticAdhesiveParameters tough = example_parameters();
  tough.bond_energy_J_per_m2 = 20.0;  // s_fail = 2 G_b / sigma_b = 50 µm = R, beyond the skin
  const ContactLaw law(ElasticPlasticAdhesiveNormal(tough), {1.0});
  Particles p;
  p.add(Vec3(0, 0, 2 * R), R, density);
  p.add(Vec3::Zero(), R, density);
  EngineSettings s;
  s.time_step = 1e-8;
  s.skin = 0.2 * R;
  Engine engine(law, std::move(p), {}, s);
  engine.setup();
  const auto place = [&](double h) {
    engine.particles().position[0] = Vec3(0, 0, 2 * R - h);
    engine.rebuild_lists();
    engine.compute_forces(s.time_step);
  };
  for (double h = 0; h <= 0.1 * R; h += 0.005 * R) place(h);  // press: a bond forms
  ASSERT_EQ(engine.pair_history(0, 1)->bond, BondState::intact);
  const double h_r = engine.pair_history(0, 1)->unloading.residual_approach;
  for (double h = 0.1 * R; h >= h_r - 0.4 * R; h -= 0.005 * R) place(h);  // open 0.4 R below h_r
  ASSERT_NE(engine.pair_history(0, 1), nullptr) << "the bonded pair left the list";
  EXPECT_EQ(engine.pair_history(0, 1)->bond, BondState::intact);
  EXPECT_LT(engine.pair_force(0, 1).z(), 0);  // tension pulls particle 0 down towards 1
  place(h_r - 1.2 * R);  // past s_fail: broken, and then forgotten by the lists
  EXPECT_EQ(engine.pair_force(0, 1).norm(), 0);
  place(h_r - 1.3 * R);
  EXPECT_EQ(engine.pair_history(0, 1), nullptr);
}

// The trajectory does not depend on when the lists are rebuilt: rebuilding
// before every step gives bitwise the run that rebuilds only when needed
// (histories merge exactly; forgotten contacts are those beyond the skin).
TEST(EngineContacts, RebuildingEveryStepChangesNothing) {
  const double L = 20 * R, H = 30 * R;
  const auto make = [&] {
    EngineSettings s;
    s.time_step = 5e-8;
    s.skin = 0.2 * R;
    s.gravity = Vec3(0, 0, -9.81 * 1e4);  // a strong g: a packing forms on the floor within the test
    s.box = PeriodicBox::periodic_xy(L, L);
    s.particle_friction = 0.5;
    std::vector<Wall> walls{Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), 0.3)};
    return Engine(elastic_plastic_law(), random_gas(60, L, H, 1.0, 11), std::move(walls), s);
  };
  Engine lazy = make(), eager = make();
  lazy.setup();
  eager.setup();
  for (int n = 0; n < 4000; ++n) {
    lazy.step();
    eager.rebuild_lists();
    eager.step();
  }
  EXPECT_LT(lazy.rebuilds() * 10, eager.rebuilds());
  // A packing has formed (18 touching pairs since broken bonds re-form when
  // pressed past h_max; 20+ before): the comparison below covers contacts.
  EXPECT_GT(lazy.touching_pairs(), 12);
  for (std::size_t i = 0; i < lazy.particles().size(); ++i) {
    ASSERT_EQ(lazy.particles().position[i], eager.particles().position[i]) << i;
    ASSERT_EQ(lazy.particles().angular_velocity[i], eager.particles().angular_velocity[i]) << i;
  }
}

// The die: a granule pressed radially into the cylinder wall by h feels the
// Hertz force of R* = R (the R2 -> inf limit) along the inward radius, and the
// die records the opposite force (the force ON the wall).
TEST(EngineContacts, DieWallPushesInward) {
  const double R_die = 20 * R, h = 0.01 * R;
  const double E_star = 1.0e9 / (2 * (1 - 0.3 * 0.3));
  const double F_hertz = 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(h, 1.5);
  for (const double angle : {0.0, 0.5, 2.0}) {
    const Vec3 radial(std::cos(angle), std::sin(angle), 0);
    Particles p;
    p.add(Vec3(1e-3, -2e-3, 0) + (R_die - R + h) * radial + Vec3(0, 0, 7 * R), R, density);
    std::vector<Wall> walls{Wall::die("die", Vec3(1e-3, -2e-3, 0), R_die, 0.3)};
    EngineSettings s;
    s.time_step = 1e-8;
    s.skin = 0.2 * R;
    Engine engine(hertz_law(), std::move(p), std::move(walls), s);
    engine.setup();
    const Vec3 F = engine.wall_contact_force(0, 0);
    EXPECT_NEAR(F.norm() / F_hertz, 1.0, 1e-9) << angle;
    EXPECT_NEAR(F.normalized().dot(-radial), 1.0, 1e-12) << angle;
    EXPECT_LT((engine.walls()[0].force + F).norm(), 1e-12 * F_hertz);
  }
}

TEST(EngineContacts, RefusesAnUnstableTimeStep) {
  Particles p;
  p.add(Vec3::Zero(), R, density);
  EngineSettings s;
  s.skin = 0.2 * R;
  const TimeStepLimits limits = time_step_limits(hertz_law(), p, s.stiffness_approach_over_radius);
  // T_R of the benchmark granule: pi R sqrt(rho/G)/(0.1631 nu + 0.8766) = 7.2073e-7 s.
  EXPECT_NEAR(limits.rayleigh_time / 7.2073e-7, 1.0, 1e-4);
  s.time_step = 0.5 * limits.rayleigh_time;
  Engine too_large(hertz_law(), p, {}, s);
  try {
    too_large.setup();
    FAIL() << "dt = 0.5 T_R accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Rayleigh"), std::string::npos) << e.what();
  }
  // Above the oscillator bound even when the Rayleigh fraction is waived.
  s.rayleigh_fraction_limit = 100;
  s.time_step = 1.01 * limits.oscillator_limit;
  Engine stiff(hertz_law(), p, {}, s);
  EXPECT_THROW(stiff.setup(), std::invalid_argument);
  s.time_step = 0.2 * limits.rayleigh_time;  // the benchmark's step passes
  Engine fine(hertz_law(), p, {}, s);
  EXPECT_NO_THROW(fine.setup());
}

}  // namespace
}  // namespace greenbody::dem
