#include "dem/engine/particles.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace greenbody::dem {

void Particles::add(const Vec3& x, double R, double density, const Vec3& v, const Vec3& omega) {
  if (!(R > 0) || !(density > 0)) throw std::invalid_argument("a particle needs a positive radius and density");
  const double m = 4.0 / 3.0 * M_PI * R * R * R * density;
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(omega);
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(R);
  mass.push_back(m);
  inverse_mass.push_back(1.0 / m);
  inverse_inertia.push_back(1.0 / (0.4 * m * R * R));
}

double Particles::translational_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i) e += 0.5 * mass[i] * velocity[i].squaredNorm();
  return e;
}

double Particles::rotational_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i) e += 0.5 * inertia(i) * angular_velocity[i].squaredNorm();
  return e;
}

double Particles::largest_radius() const {
  return radius.empty() ? 0.0 : *std::max_element(radius.begin(), radius.end());
}
double Particles::smallest_radius() const {
  return radius.empty() ? 0.0 : *std::min_element(radius.begin(), radius.end());
}
double Particles::smallest_mass() const { return mass.empty() ? 0.0 : *std::min_element(mass.begin(), mass.end()); }

}  // namespace greenbody::dem
