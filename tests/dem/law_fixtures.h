#pragma once
// Laws and pairs shared by the contact-law tests: the three families with the
// parameters of the bundled example (granule-tests README: E = 1 GPa,
// nu = 0.3, sigma_y = 5 MPa, bond strength 0.8 MPa), R = 50 µm.
#include <memory>

#include "dem/law/contact_law.h"
#include "dem/law/sampling.h"

namespace greenbody::dem::testing {

inline constexpr double R = 50e-6;              // granule radius [m]
inline constexpr double mass = 3.632e-9;        // granule mass [kg] (bench/dem README)

inline ElasticPlasticAdhesiveParameters example_parameters() { return {}; }

inline ContactLaw hertz_law(double restitution = 1.0) {
  return ContactLaw(HertzNormal({1.0e9, 0.3}), {restitution});
}
inline ContactLaw elastic_plastic_law(const ElasticPlasticAdhesiveParameters& p = example_parameters()) {
  return ContactLaw(ElasticPlasticAdhesiveNormal(p), {1.0});
}
inline ContactLaw tabulated_from(const ContactLaw& preset, double radius = R) {
  return ContactLaw(TabulatedNormal(sample_tables(preset, radius, natural_reference_stress(preset))), preset.damping());
}
inline ContactPair equal_pair(double friction = 0.5) { return ContactPair::particles(R, R, mass, mass, friction); }

// One contact driven step by step, for tests that need a hand on the history.
struct Probe {
  const ContactLaw& law;
  ContactPair pair;
  ContactHistory history{};
  double u = 0;  // tangential displacement [m]
  ContactResponse at(double h, double u_t = 0) {
    ContactKinematics k;
    k.approach = h;
    k.tangential_increment = Vec3(u_t - u, 0, 0);
    u = u_t;
    return law.evaluate(pair, k, history);
  }
};

}  // namespace greenbody::dem::testing
