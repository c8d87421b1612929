// Energy balance with friction and rotation (issue 6, Verification): an
// undamped elastic Hertz–Mindlin system in which the only loss is the work of
// friction. The engine accumulates that work (EngineSettings::track_slip_energy,
// ContactResponse::slip_energy = mean friction force x slip of each sliding
// step), so
//   kinetic (translation + rotation) + Hertz normal energy
//   + tangential spring energy + accumulated frictional work = const
// up to the O(dt^2) error of velocity Verlet — an independent check of the
// torques, arms and tangential kinematics (a wrong arm or sign makes the
// spin take or give energy the contacts did not account for).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "test_engine_fixtures.h"

namespace greenbody::dem {
namespace {
using namespace testing;


// 150 granules (radii R and 3R, volume fraction 0.14) in a box periodic in x and y between a floor
// and a ceiling (both frictional), mu = 0.5 between granules, no damping, no
// gravity, random velocities and spins.
TEST(ContactEnergy, FrictionalWorkClosesTheEnergyBalance) {
  const double L = 30 * R, H = 30 * R;
  EngineSettings s = periodic_xy_settings(L, 4e-9);  // ~ 1/500 of the shortest contact time at these speeds
  s.particle_friction = 0.5;
  s.track_slip_energy = true;
  Particles gas = random_gas(150, L, H, 4.0, 11);
  // Spin them too: rotation must enter the balance.
  for (std::size_t i = 0; i < gas.size(); ++i) {
    const double a = static_cast<double>(i);
    gas.angular_velocity[i] = Vec3(std::sin(1.0 + a), std::cos(2.0 + a), std::sin(3.0 * a)) * (1.0 / gas.radius[i]);
  }
  Engine engine(hertz_law(1.0), std::move(gas), floor_and_ceiling(H, 0.3), s);
  engine.setup();
  const auto closed_energy = [](const Engine& e) { return mechanical_energy(e) + e.slip_energy(); };
  const double E0 = closed_energy(engine);
  const int blocks = 100, steps_per_block = 1000;
  const auto [worst, contacts_seen] = run_tracking_energy(engine, blocks, steps_per_block, E0, closed_energy);
  const double E_mech = mechanical_energy(engine);
  const double balance = (E_mech + engine.slip_energy()) / E0 - 1;
  std::printf("[ friction energy ] %ld steps, %ld rebuilds, contacts at samples %ld: frictional work %.4f of E0, "
              "mechanical energy left %.4f, balance error %.3e, largest %.3e\n",
              engine.steps_done(), engine.rebuilds(), contacts_seen, engine.slip_energy() / E0, E_mech / E0, balance,
              worst);
  EXPECT_EQ(engine.steps_done(), static_cast<long>(blocks) * steps_per_block);
  EXPECT_GT(contacts_seen, 0);
  // Friction must have done real work, else the test proves nothing.
  EXPECT_GT(engine.slip_energy(), 0.05 * E0);
  EXPECT_LT(std::abs(balance), 1e-3);
  EXPECT_LT(worst, 1e-3);
}

// Without tracking the accumulator stays zero (the force loop skips it).
TEST(ContactEnergy, SlipEnergyIsZeroUnlessTracked) {
  const double L = 20 * R, H = 20 * R;
  Engine engine(hertz_law(1.0), random_gas(50, L, H, 6.0, 3), {}, periodic_xy_settings(L, 2e-8));
  engine.run(2000);
  EXPECT_EQ(engine.slip_energy(), 0.0);
}

}  // namespace
}  // namespace greenbody::dem
