#pragma once
// The granules of a DEM run in structure-of-arrays form: one array per
// quantity, indexed by the particle id, so the integrator streams through
// exactly the quantities it updates and the force loop touches only
// positions, velocities and radii (LAMMPS's atom arrays follow the same idea).
//
// Granules are homogeneous solid spheres: I = (2/5) m R^2.
#include <cstddef>
#include <vector>

#include "dem/law/contact.h"

namespace greenbody::dem {

struct Particles {
  std::vector<Vec3> position;          // x [m] (periodic directions kept in [0, L))
  std::vector<Vec3> velocity;          // v [m/s]
  std::vector<Vec3> angular_velocity;  // omega [rad/s]
  std::vector<Vec3> force;             // F [N], total of the last force evaluation
  std::vector<Vec3> torque;            // T [N m] about the centre
  std::vector<double> radius;          // R [m]
  std::vector<double> mass;            // m [kg]
  std::vector<double> inverse_mass;    // 1/m [1/kg]
  std::vector<double> inverse_inertia; // 1/I [1/(kg m^2)], I = 2/5 m R^2

  std::size_t size() const { return position.size(); }

  // Appends a sphere of the given radius and density at rest (or moving).
  void add(const Vec3& x, double radius, double density, const Vec3& v = Vec3::Zero(),
           const Vec3& omega = Vec3::Zero());

  double inertia(std::size_t i) const { return 1.0 / inverse_inertia[i]; }
  double translational_energy() const;  // sum m v^2 / 2 [J]
  double rotational_energy() const;     // sum I omega^2 / 2 [J]
  double largest_radius() const;
  double smallest_radius() const;
  double smallest_mass() const;
};

}  // namespace greenbody::dem
