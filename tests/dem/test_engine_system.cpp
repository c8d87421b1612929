// System-level verification of the engine (issue 6): energy conservation of an
// undamped elastic packing and bitwise reproducibility for a thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "test_engine_fixtures.h"

namespace greenbody::dem {
namespace {
using namespace testing;


// 50 granules (radii R and 3R) bouncing in a box periodic in x and y between a
// floor and a ceiling, frictionless, undamped, no gravity: velocity Verlet is
// symplectic, so the energy must not drift (only O(dt^2) fluctuations inside
// contacts).
TEST(EngineSystem, UndampedPackingConservesEnergy) {
  const double L = 20 * R, H = 20 * R;
  EngineSettings s = periodic_xy_settings(L, 2e-8);  // ~ 1/100 of the shortest contact time at these speeds
  s.particle_friction = 0;
  Engine engine(hertz_law(1.0), random_gas(50, L, H, 6.0, 3), floor_and_ceiling(H, 0.0), s);
  engine.setup();
  const double E0 = mechanical_energy(engine);
  const auto [worst, contacts_seen] =
      run_tracking_energy(engine, 100, 1000, E0, [](const Engine& e) { return mechanical_energy(e); });
  const double drift = mechanical_energy(engine) / E0 - 1;
  std::printf("[ energy ] %ld steps, %ld rebuilds, contacts at samples %ld: drift %.3e, largest deviation %.3e\n",
              engine.steps_done(), engine.rebuilds(), contacts_seen, drift, worst);
  EXPECT_EQ(engine.steps_done(), 100000);
  EXPECT_GT(contacts_seen, 0);
  EXPECT_LT(std::abs(drift), 1e-3);
  EXPECT_LT(worst, 1e-3);
}

// The lists keep the branch caches only for families that read them (Hertz:
// the 48-byte step state alone, contact_lists.h), and either storage goes
// through a checkpoint: a run saved at step 1500 and resumed in a new engine
// ends bitwise where the uninterrupted run does.
TEST(EngineSystem, SplitHistoriesResumeBitwiseFromACheckpoint) {
  for (const bool hertz : {true, false}) {
    const auto make = [&] { return falling_gas(hertz ? hertz_law(0.5) : elastic_plastic_law(), falling_gas_settings()); };
    Engine whole = make();
    EXPECT_EQ(whole.lists().has_branch_cache(), !hertz);
    whole.run(1500);
    std::stringstream state;
    whole.save_state(state);
    whole.run(1500);
    Engine resumed = make();
    resumed.restore_state(state, "checkpoint");
    resumed.run(1500);
    const Particles &a = whole.particles(), &b = resumed.particles();
    EXPECT_TRUE(a.position == b.position && a.velocity == b.velocity && a.angular_velocity == b.angular_velocity &&
                a.force == b.force && a.torque == b.torque)
        << (hertz ? "hertz" : "elastic-plastic");
    EXPECT_GT(whole.touching_pairs(), 0);  // the run had contacts to carry
  }
}

// The same run twice gives bitwise the same state, with one thread and with
// two; and (the reduction is in a fixed order) one thread equals two.
TEST(EngineSystem, BitwiseReproducibleForAGivenThreadCount) {
  const auto run = [&](int threads) {
    omp_set_num_threads(threads);
    EngineSettings s = falling_gas_settings();
    s.parallel_threshold = 0;  // use the team even for this small system
    Engine engine = falling_gas(elastic_plastic_law(), s);
    engine.run(3000);
    return engine.particles();
  };
  const int saved = omp_get_max_threads();
  const Particles one_a = run(1), one_b = run(1), two_a = run(2), two_b = run(2);
  omp_set_num_threads(saved);
  const auto same = [](const Particles& a, const Particles& b) {
    return a.position == b.position && a.velocity == b.velocity && a.angular_velocity == b.angular_velocity &&
           a.force == b.force && a.torque == b.torque;
  };
  EXPECT_TRUE(same(one_a, one_b));
  EXPECT_TRUE(same(two_a, two_b));
  EXPECT_TRUE(same(one_a, two_a));
  // ... and the run did something: contacts formed on the floor.
  double largest_force = 0;
  for (const Vec3& F : one_a.force) largest_force = std::max(largest_force, F.norm());
  EXPECT_GT(largest_force, 0);
}

// Each thread keeps its own block of particles, cut by contact count at every
// rebuild (engine.h): blocks of a team of three (uneven, more threads than
// this machine's cores) and a team that changes size between steps give
// bitwise the one-thread run, bonds and wall contacts included.
TEST(EngineSystem, BitwiseTheSameForThreeThreadsAndATeamThatChanges) {
  const int saved = omp_get_max_threads();
  const auto make = [&] {
    EngineSettings s = falling_gas_settings();
    s.parallel_threshold = 0;  // use the team even for this small system
    return falling_gas(elastic_plastic_law(), s);
  };
  omp_set_num_threads(1);
  Engine one = make();
  one.run(3000);
  omp_set_num_threads(3);
  Engine changing = make();
  changing.run(1500);
  omp_set_num_threads(2);
  changing.run(1500);
  omp_set_num_threads(saved);
  const Particles &a = one.particles(), &b = changing.particles();
  EXPECT_TRUE(a.position == b.position && a.velocity == b.velocity && a.angular_velocity == b.angular_velocity &&
              a.force == b.force && a.torque == b.torque);
  EXPECT_EQ(one.walls()[0].force, changing.walls()[0].force);
  // The lists rebuilt inside the step loops (on teams of one, three and two
  // threads, engine.cpp rebuild_on_team) are the same rows, entry for entry.
  EXPECT_GT(one.rebuilds(), 2);  // not only setup's
  EXPECT_EQ(one.rebuilds(), changing.rebuilds());
  const ContactLists &la = one.lists(), &lb = changing.lists();
  ASSERT_EQ(la.pair_entries(), lb.pair_entries());
  ASSERT_EQ(la.wall_entries(), lb.wall_entries());
  bool same_rows = true;
  for (std::size_t i = 0; i < a.size(); ++i)
    same_rows = same_rows && la.pair_begin(i) == lb.pair_begin(i) && la.second_begin(i) == lb.second_begin(i) &&
                la.wall_begin(i) == lb.wall_begin(i);
  for (ContactLists::Index k = 0; k < la.pair_entries(); ++k)
    same_rows = same_rows && la.partner(k) == lb.partner(k) && la.second_entry(k) == lb.second_entry(k);
  for (ContactLists::Index q = 0; q < la.wall_entries(); ++q) same_rows = same_rows && la.wall_of(q) == lb.wall_of(q);
  EXPECT_TRUE(same_rows);
  EXPECT_GT(one.touching_pairs(), 0);
  EXPECT_GT(one.walls()[0].force.norm(), 0);  // the granules rest on the floor
  // The phase timers ran (the engine's own profile, bench-compact's summary).
  const PhaseSeconds& p = changing.phase_seconds();
  EXPECT_GT(p.forces, 0);
  EXPECT_GT(p.rebuild, 0);
  EXPECT_GT(p.drift + p.reduction + p.walls, 0);
}

}  // namespace
}  // namespace greenbody::dem
