#pragma once
// Small systems shared by the engine tests (tests/dem/test_engine_*.cpp).
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dem/engine/engine.h"
#include "law_fixtures.h"

namespace greenbody::dem::testing {

inline constexpr double density = 6936.0;  // kg/m^3, bench/dem README (m = 3.632e-9 kg at R = 50 µm)

// Random sequential addition of spheres of radius R or 3R (every fifth is
// large: a size ratio of 3) in a box periodic in x and y, [0, L)^2 x [0, H],
// no overlaps, random velocities of magnitude up to `speed`. Keep the volume
// fraction well below the RSA jamming limit (~0.38).
inline Particles random_gas(std::size_t count, double L, double H, double speed, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PeriodicBox box = PeriodicBox::periodic_xy(L, L);
  Particles p;
  while (p.size() < count) {
    const double r = (p.size() % 5 == 4) ? 3 * R : R;
    const Vec3 x(L * u(rng), L * u(rng), r + (H - 2 * r) * u(rng));
    bool free = true;
    for (std::size_t j = 0; j < p.size() && free; ++j)
      free = box.minimum_image(x - p.position[j]).norm() > r + p.radius[j] + 0.01 * R;
    if (!free) continue;
    const Vec3 v(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    p.add(x, r, density, speed * v);
  }
  return p;
}

// Settings of a box periodic in x and y, [0, L)^2, time step dt, neighbour
// skin 0.2 R; the rest (friction, gravity, damping) at the engine's defaults.
inline EngineSettings periodic_xy_settings(double L, double time_step) {
  EngineSettings s;
  s.time_step = time_step;
  s.skin = 0.2 * R;
  s.box = PeriodicBox::periodic_xy(L, L);
  return s;
}

// A floor at z = 0 and a ceiling at z = H facing it, wall friction mu.
inline std::vector<Wall> floor_and_ceiling(double H, double mu) {
  return {Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), mu), Wall::plane("ceiling", Vec3(0, 0, H), -Vec3::UnitZ(), mu)};
}

// 80 granules falling onto a floor in a box periodic in x and y: contacts
// form, bond and slide within a few thousand steps.
inline constexpr double kGasWidth = 20 * R, kGasHeight = 30 * R;
inline EngineSettings falling_gas_settings() {
  EngineSettings s = periodic_xy_settings(kGasWidth, 5e-8);
  s.gravity = Vec3(0, 0, -9.81e4);
  s.particle_friction = 0.58;
  return s;
}
inline Engine falling_gas(const ContactLaw& law, const EngineSettings& s) {
  std::vector<Wall> walls{Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), 0.3)};
  return Engine(law, random_gas(80, kGasWidth, kGasHeight, 1.0, 5), std::move(walls), s);
}

// An energy that must stay constant, sampled over a run of `blocks` blocks of
// `steps_per_block` steps: the largest |E / E0 - 1| after a block, and the
// touching pairs summed over the samples (a run without contacts proves nothing).
struct EnergyTrace {
  double largest_deviation = 0;
  long contacts_seen = 0;
};
template <class Energy>
EnergyTrace run_tracking_energy(Engine& engine, int blocks, int steps_per_block, double E0, const Energy& energy) {
  EnergyTrace t;
  for (int block = 0; block < blocks; ++block) {
    engine.run(steps_per_block);
    t.largest_deviation = std::max(t.largest_deviation, std::abs(energy(engine) / E0 - 1));
    t.contacts_seen += engine.touching_pairs();
  }
  return t;
}

// The Hertz elastic energy of a contact, (8/15) E* sqrt(R*) h^{5/2}.
inline double hertz_energy(double E_star, double R_star, double h) {
  return h > 0 ? 8.0 / 15.0 * E_star * std::sqrt(R_star) * std::pow(h, 2.5) : 0.0;
}

// Mechanical energy of a Hertz-Mindlin packing: kinetic, rotational, the shear
// springs and the Hertz energy of every pair and wall contact (brute force over
// all pairs, independent of the engine's neighbour lists).
inline double mechanical_energy(const Engine& engine) {
  const Particles& P = engine.particles();
  const double E_star = engine.law().elastic().effective_modulus();
  const PeriodicBox& box = engine.settings().box;
  double e = P.translational_energy() + P.rotational_energy() + engine.tangential_spring_energy();
  for (std::size_t i = 0; i < P.size(); ++i) {
    for (std::size_t j = i + 1; j < P.size(); ++j) {
      const double h = P.radius[i] + P.radius[j] - box.minimum_image(P.position[i] - P.position[j]).norm();
      e += hertz_energy(E_star, P.radius[i] * P.radius[j] / (P.radius[i] + P.radius[j]), h);
    }
    for (const Wall& w : engine.walls())
      e += hertz_energy(E_star, P.radius[i], P.radius[i] - w.proximity(P.position[i]).distance);
  }
  return e;
}

}  // namespace greenbody::dem::testing
