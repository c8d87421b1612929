#include "dem/law/contact_law.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace greenbody::dem {

ContactPair ContactPair::particles(double R1, double R2, double m1, double m2, double friction, bool bonding) {
  return {R1 * R2 / (R1 + R2), m1 * m2 / (m1 + m2), friction, bonding};
}

ContactPair ContactPair::wall(double R, double m, double friction, bool bonding) {
  return {R, m, friction, bonding};
}

double UnloadingBranch::secant_stiffness() const {
  const double span = h_max - residual_approach;
  return span > 0 ? force_max / span : 0.0;
}

double BondEnvelope::envelope(double s) const {
  const double s_peak = peak_opening();
  if (s <= 0) return 0;
  if (s <= s_peak) return stiffness * s;
  if (s >= failure_opening) return 0;
  return pull_off_force * (failure_opening - s) / (failure_opening - s_peak);
}

BondEnvelope make_bond_envelope(double pull_off_force, double work_of_separation, double tangential_strength,
                                const UnloadingBranch& unloading) {
  BondEnvelope b;
  if (!(pull_off_force > 0)) return b;
  b.pull_off_force = pull_off_force;
  // The bond is loaded in tension by the same elastic body that unloads: its
  // stiffness is the unloading stiffness at h_max (the flat-punch 2 E* a_max
  // for Thornton–Ning).
  b.stiffness = unloading.elastic_stiffness();
  b.tangential_strength = tangential_strength;
  const double s_peak = b.peak_opening();
  b.failure_opening = std::max(2.0 * work_of_separation / pull_off_force, 2.0 * s_peak);
  return b;
}

ElasticPlasticAdhesiveNormal::ElasticPlasticAdhesiveNormal(const ElasticPlasticAdhesiveParameters& p)
    : p_(p),
      elastic_{p.youngs_modulus_Pa, p.poisson_ratio},
      E_star_(elastic_.effective_modulus()),
      G_star_(elastic_.effective_shear_modulus()),
      plastic_pressure_(p.hardness_factor * p.yield_stress_Pa) {}

double DampingParameters::coefficient() const {
  if (restitution >= 1.0) return 0.0;
  const double ln_e = std::log(restitution);
  const double beta = ln_e / std::sqrt(ln_e * ln_e + M_PI * M_PI);
  return 2.0 * std::sqrt(5.0 / 6.0) * std::abs(beta);
}

ContactLaw::ContactLaw(NormalModel normal, DampingParameters damping)
    : normal_(std::move(normal)), damping_(damping), damping_coefficient_(damping.coefficient()) {
  if (!(damping.restitution > 0.0 && damping.restitution <= 1.0))
    throw std::invalid_argument("coefficient of restitution must lie in (0, 1]");
}

std::string ContactLaw::family() const {
  struct Name {
    const char* operator()(const HertzNormal&) const { return "hertz_mindlin"; }
    const char* operator()(const ElasticPlasticAdhesiveNormal&) const { return "elastic_plastic_adhesive"; }
    const char* operator()(const TabulatedNormal&) const { return "tabulated"; }
  };
  return std::visit(Name{}, normal_);
}

const ElasticConstants& ContactLaw::elastic() const {
  return std::visit([](const auto& n) -> const ElasticConstants& { return n.elastic(); }, normal_);
}

double ContactHistory::bond_strength_fraction() const {
  const double s_peak = bond_envelope.peak_opening();
  if (bond != BondState::intact) return 0;
  if (bond_opening_max <= s_peak) return 1;
  return bond_envelope.envelope(bond_opening_max) / bond_envelope.pull_off_force;
}

double ContactLaw::max_stiffness(double h_max, const ContactPair& pair) const {
  if (!(h_max > 0)) return 0;
  return std::visit(
      [&](const auto& normal) {
        const LoadingPoint L = normal.loading(h_max, pair.effective_radius);
        const UnloadingBranch U = normal.unloading_branch(h_max, pair.effective_radius, L);
        const double k_unload = U.elastic_stiffness();
        const double k_shear = 8.0 * normal.elastic().effective_shear_modulus() * U.contact_radius_max;
        return std::max({L.stiffness, k_unload, k_shear});
      },
      normal_);
}

namespace detail {

BondResponse bond_tension(double s, ContactHistory& history) {
  const BondEnvelope& env = history.bond_envelope;
  BondResponse b;
  if (s >= env.failure_opening) {
    history.bond = BondState::broken;
    b.broke = true;
    return b;
  }
  const double s_peak = env.peak_opening();
  if (s > s_peak && s > history.bond_opening_max) history.bond_opening_max = s;
  if (history.bond_opening_max > s_peak) {
    // Damaged: secant to the origin through the envelope at the largest opening.
    const double s_d = history.bond_opening_max;
    b.stiffness = env.envelope(s_d) / s_d;
    b.tension = b.stiffness * s;
    if (s >= s_d) b.stiffness = -env.pull_off_force / (env.failure_opening - s_peak);  // softening tangent
  } else {
    b.stiffness = env.stiffness;
    b.tension = env.stiffness * s;
  }
  return b;
}

void tangential_update(TangentialRule rule, const ContactPair& pair, const ContactKinematics& kin,
                       double shear_modulus, double damping_coefficient, double tension, ContactHistory& history,
                       ContactResponse& r) {
  if (rule == TangentialRule::liggghts)
    tangential_update_for<TangentialRule::liggghts, true>(pair, kin, shear_modulus, damping_coefficient, tension,
                                                          history, r);
  else
    tangential_update_for<TangentialRule::dissipative, true>(pair, kin, shear_modulus, damping_coefficient, tension,
                                                             history, r);
}

}  // namespace detail
}  // namespace greenbody::dem
