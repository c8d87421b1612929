#include "dem/engine/time_step.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace greenbody::dem {

TimeStepLimits time_step_limits(const ContactLaw& law, const Particles& P, double approach_over_radius) {
  TimeStepLimits limits;
  limits.reference_approach_over_radius = approach_over_radius;
  if (P.size() == 0) return limits;
  const ElasticConstants& el = law.elastic();
  const double G = el.youngs_modulus / (2.0 * (1.0 + el.poisson_ratio));

  // The extreme granules: the smallest radius (shortest T_R) and the largest.
  std::size_t small = 0, large = 0;
  for (std::size_t i = 1; i < P.size(); ++i) {
    if (P.radius[i] < P.radius[small]) small = i;
    if (P.radius[i] > P.radius[large]) large = i;
  }
  const double R_s = P.radius[small];
  const double rho_s = P.mass[small] / (4.0 / 3.0 * M_PI * R_s * R_s * R_s);
  limits.rayleigh_time = M_PI * R_s * std::sqrt(rho_s / G) / (0.1631 * el.poisson_ratio + 0.8766);

  const auto bound = [&](const ContactPair& pair, double smaller_radius) {
    const double k = law.max_stiffness(approach_over_radius * smaller_radius, pair);
    return 2.0 * std::sqrt(2.0 / 7.0 * pair.effective_mass / k);
  };
  const double R_l = P.radius[large], m_s = P.mass[small], m_l = P.mass[large];
  limits.oscillator_limit = std::min({bound(ContactPair::particles(R_s, R_s, m_s, m_s, 0), R_s),
                                      bound(ContactPair::particles(R_l, R_l, m_l, m_l, 0), R_l),
                                      bound(ContactPair::particles(R_s, R_l, m_s, m_l, 0), R_s),
                                      bound(ContactPair::wall(R_s, m_s, 0), R_s),
                                      bound(ContactPair::wall(R_l, m_l, 0), R_l)});
  return limits;
}

void check_time_step(double dt, const TimeStepLimits& limits, double rayleigh_fraction) {
  std::ostringstream why;
  why.precision(4);
  if (!(dt > 0)) {
    why << "time step dt = " << dt << " s must be positive";
    throw std::invalid_argument(why.str());
  }
  if (dt > rayleigh_fraction * limits.rayleigh_time) {
    why << "time step dt = " << dt << " s exceeds " << rayleigh_fraction << " x the Rayleigh time T_R = "
        << limits.rayleigh_time << " s (dt/T_R = " << dt / limits.rayleigh_time
        << "); lower the step or use mass scaling";
    throw std::invalid_argument(why.str());
  }
  if (dt > limits.oscillator_limit) {
    why << "time step dt = " << dt << " s exceeds the stable step 2 sqrt(m_eff/k_max) = " << limits.oscillator_limit
        << " s of the stiffest contact (k_max of the law at h/R = " << limits.reference_approach_over_radius
        << "); lower the step";
    throw std::invalid_argument(why.str());
  }
}

}  // namespace greenbody::dem
