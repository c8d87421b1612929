#pragma once
// The stable-step check of the explicit integrator (refuse to run above it).
//
// Two bounds, both evaluated for the extreme granules of the run (smallest and
// largest radius, with each other and with a wall):
//  * Rayleigh time T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (Li et al.
//    2005; Thornton 2015, sec. 2.6), the time a Rayleigh surface wave crosses
//    the granule: dt must stay below a fraction of it (0.2 in the LIGGGHTS
//    tradition; the limit is a setting).
//  * Oscillator bound of central differences dt < 2/omega = 2 sqrt(m_eff/k)
//    (e.g. Hughes 1987, sec. 9.3), with k = ContactLaw::max_stiffness at a
//    reference approach. The stiffest mode of a contact between rotating
//    spheres is the tangential one with rolling: relative tangential
//    acceleration F_t (1/m_i + 1/m_j + l_i^2/I_i + l_j^2/I_j) = F_t 7/(2 m*)
//    for solid spheres, so m_eff = (2/7) m* (conservative for the normal
//    mode, m_eff = m*).
#include "dem/engine/particles.h"
#include "dem/law/contact_law.h"

namespace greenbody::dem {

struct TimeStepLimits {
  double rayleigh_time = 0;      // T_R of the smallest granule [s]
  double oscillator_limit = 0;   // min over pairs of 2 sqrt(m_eff/k_max) [s]
  double reference_approach_over_radius = 0;  // h/R the stiffness was taken at
};

// k_max is taken at h = approach_over_radius x (the smaller radius of the pair).
TimeStepLimits time_step_limits(const ContactLaw& law, const Particles& particles, double approach_over_radius);

// Throws std::invalid_argument, saying which bound is violated and by how much,
// when dt > rayleigh_fraction T_R or dt > oscillator_limit.
void check_time_step(double dt, const TimeStepLimits& limits, double rayleigh_fraction);

}  // namespace greenbody::dem
