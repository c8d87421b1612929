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
  const Vec3& n = kin.normal;
  const bool bonded = history.bond == BondState::intact;
  // While bonded, the area made at h_max stays attached (as far as the bond is
  // intact) and carries the shear, in compression and in tension alike.
  const double f = bonded ? history.bond_strength_fraction() : 0.0;
  const double a_t = bonded ? std::max(r.contact_radius, f * history.unloading.contact_radius_max) : r.contact_radius;
  const double k_t = 8.0 * shear_modulus * a_t;
  const double k_old = history.tangential_stiffness;

  Vec3 spring = history.tangential_force;
  if (rule == TangentialRule::liggghts) {
    spring = k_old > 0 ? Vec3(spring * (k_t / k_old)) : Vec3::Zero();
    spring -= k_t * kin.tangential_increment;
    spring -= n.dot(spring) * n;
  } else {
    // Rotate with the contact plane (project, keep the magnitude), then let a
    // softer contact carry less but never let a stiffer one add energy.
    const double magnitude = spring.norm();
    if (magnitude > 0) {
      spring -= n.dot(spring) * n;
      const double projected = spring.norm();
      spring = projected > 0 ? Vec3(spring * (magnitude / projected)) : Vec3::Zero();
    }
    spring = k_old > 0 ? Vec3(spring * std::min(1.0, k_t / k_old)) : Vec3::Zero();
    spring -= k_t * kin.tangential_increment;
  }
  Vec3 damping = Vec3::Zero();
  if (damping_coefficient > 0 && k_t > 0)
    damping = -damping_coefficient * std::sqrt(k_t * pair.effective_mass) * kin.tangential_velocity;

  const auto coulomb = [&] {
    return pair.friction * (rule == TangentialRule::liggghts ? std::abs(r.normal_force) : std::max(r.normal_force, 0.0));
  };
  double cap = coulomb();
  if (bonded && f > 0) {
    const double ratio = std::min(tension / (f * history.bond_envelope.pull_off_force), 1.0);
    cap += f * history.bond_envelope.tangential_strength * std::sqrt(1.0 - ratio * ratio);
  }
  if (bonded && spring.norm() > cap) {
    // Combined normal/shear failure of the bond: tension and bonded shear go at once.
    history.bond = BondState::broken;
    r.bond_broke = true;
    if (r.branch == Branch::tension) {
      r = ContactResponse{};
      r.bond_broke = true;
      history.tangential_force.setZero();
      history.tangential_stiffness = 0;
      return;
    }
    cap = coulomb();
  }
  Vec3 total = spring + damping;
  if (rule == TangentialRule::liggghts) {
    if (spring.norm() > cap) {
      spring *= cap / spring.norm();
      total = spring;
      r.sliding = true;
    }
  } else if (total.norm() > cap) {
    total *= cap / total.norm();
    const double stored = spring.norm();
    if (stored > cap) spring *= cap / stored;  // the spring never holds more than the cap
    r.sliding = true;
  }
  history.tangential_force = spring;
  history.tangential_stiffness = k_t;
  r.tangential_force = total;
  r.tangential_stiffness = k_t;
  r.tangential_cap = cap;
}

}  // namespace detail
}  // namespace greenbody::dem
