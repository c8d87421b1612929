#pragma once
// The contact law of DESIGN.md: one implementation, fitted by calibrate and
// simulated by the DEM.
//
// Sub-models in the spirit of LAMMPS GRANULAR: a normal model (one of the
// families of normal_models.h / tabulated_normal.h), a shared bond model
// (tension envelope with irreversible softening), a Mindlin-type tangential
// spring with Coulomb cap and tangential bond strength, and viscous damping.
// Parameters live in the law; everything a contact remembers lives in its
// ContactHistory (MercuryDPM's split). Particle–particle and particle–wall
// contacts take the same code path (a wall is R2 -> inf, ContactPair::wall).
//
// Branch logic (per contact, history h_max):
//   h >= h_max            virgin loading F_L(h); h_max <- h
//   h_r < h < h_max       elastic unloading/reloading F_max xi^n through (h_max, F_max)
//   h <= h_r, bonded      tension -T(s), s = h_r - h, up to the pull-off force, softening,
//                         broken at s_fail (secant unloading once damaged); a broken
//                         bond is made again only by pressing past h_max
//   otherwise             separated, F = 0
// Tangential: k_t = 8 G* a (Mindlin 1949) with a the contact radius (while
// bonded, the bonded radius f a_max, f the bond's strength fraction); the
// spring follows the family's TangentialRule (contact.h): LIGGGHTS's history
// for Hertz–Mindlin, a dissipative rescaling for the others. Cap mu F_N plus,
// while bonded, f F_tb sqrt(1 - (T/(f F_b))^2); a spring above the bonded cap
// breaks the bond (combined criterion: an ellipse in (T/F_b, F_T/F_tb)).
// Damping: LIGGGHTS's restitution-based viscous damping (Tsuji et al. 1992 as
// set in LIGGGHTS `model hertz`): gamma = 2 sqrt(5/6) |beta| sqrt(k m*),
// beta = ln e / sqrt(ln^2 e + pi^2), with k_t (tangential) and, normal, k =
// dF_N/dh for Hertz, dF_L/dh on virgin loading and the elastic stiffness at
// h_max on the elastic and bonded branches of the other families (constant
// per h_max, so the damping does not jump where the branch changes at speed).
#include <algorithm>
#include <limits>
#include <string>
#include <variant>

#include "dem/law/contact.h"
#include "dem/law/normal_models.h"
#include "dem/law/tabulated_normal.h"

namespace greenbody::dem {

using NormalModel = std::variant<HertzNormal, ElasticPlasticAdhesiveNormal, TabulatedNormal>;

struct DampingParameters {
  double restitution = 1.0;  // e in (0, 1]; 1 = no damping
  // 2 sqrt(5/6) |beta|, the factor of sqrt(k m*) in the damping coefficient.
  double coefficient() const;
};

class ContactLaw {
 public:
  ContactLaw(NormalModel normal, DampingParameters damping);

  // Advance one contact to the given kinematics; updates its history.
  ContactResponse evaluate(const ContactPair& pair, const ContactKinematics& kinematics,
                           ContactHistory& history) const {
    return std::visit([&](const auto& normal) { return evaluate_with(normal, pair, kinematics, history); },
                      normal_);
  }
  // The engine's force loop calls this once per step so the family is resolved
  // outside the loop (no dispatch per contact).
  template <class Function>
  decltype(auto) visit(Function&& f) const {
    return std::visit(std::forward<Function>(f), normal_);
  }
  template <class Normal>
  ContactResponse evaluate_with(const Normal& normal, const ContactPair& pair,
                                const ContactKinematics& kinematics, ContactHistory& history) const;

  // Largest normal or tangential stiffness a contact that reached h_max can
  // show (the unloading tangent at h_max), for the stable time step
  // dt < 2 sqrt(m*/k) of the explicit integrator.
  double max_stiffness(double h_max, const ContactPair& pair) const;

  std::string family() const;
  const ElasticConstants& elastic() const;
  const NormalModel& normal() const { return normal_; }
  const DampingParameters& damping() const { return damping_; }
  double damping_coefficient() const { return damping_coefficient_; }  // damping().coefficient(), as used

 private:
  NormalModel normal_;
  DampingParameters damping_;
  double damping_coefficient_;
};

// --------------------------------------------------------------------------
namespace detail {
// Tension carried by a bond at opening s (> 0), with irreversible softening:
// past the peak the largest opening reached is remembered and the bond unloads
// along the secant to the origin.
struct BondResponse {
  double tension = 0, stiffness = 0;
  bool broke = false;
};
BondResponse bond_tension(double opening, ContactHistory& history);

// The shear spring, the bond's shear failure and the tangential damping; may
// break the bond (then a contact in tension separates). The general entry
// point; the engine and evaluate_with use the template below, compiled for
// the family (no bond code for families that cannot bond).
void tangential_update(TangentialRule rule, const ContactPair& pair, const ContactKinematics& kinematics,
                       double shear_modulus, double damping_coefficient, double tension,
                       ContactHistory& history, ContactResponse& response);

// How the stored shear spring follows a change of the tangential stiffness
// k_old -> k_t, by the family's TangentialRule (contact.h). The rule lives here
// once: tangential_update_for applies the factor, and the engine's energy
// balance (EngineSettings::track_slip_energy) takes the spring energy the
// rescale adds from energy_gain.
template <TangentialRule rule>
struct SpringRescale {
  // The factor on the stored force (k_old > 0): LIGGGHTS keeps the stored
  // displacement (F scaled by k_t/k_old); the dissipative rule scales F by
  // min(1, k_t/k_old), so a stiffer contact never adds energy.
  static double factor(double k_old, double k_t) {
    if constexpr (rule == TangentialRule::liggghts) return k_t / k_old;
    else return std::min(1.0, k_t / k_old);
  }
  // The spring energy |F|^2/(2k) gained by the rescale of a stored force of
  // squared magnitude spring2_old, before the step's increment (the
  // projection onto the new contact plane is left out: second order in the
  // rotation). Liggghts: e_old (k_t/k_old - 1); dissipative, s = min(1,
  // k_t/k_old): e_old (s^2 k_old/k_t - 1) <= 0.
  static double energy_gain(double spring2_old, double k_old, double k_t) {
    if (!(k_old > 0) || !(k_t > 0) || spring2_old == 0) return 0.0;
    const double e_old = 0.5 * spring2_old / k_old;
    const double ratio = k_t / k_old;
    if constexpr (rule == TangentialRule::liggghts) return e_old * (ratio - 1);
    else {
      const double scale = std::min(1.0, ratio);
      return e_old * (scale * scale / ratio - 1);
    }
  }
};

template <TangentialRule rule, bool can_bond>
[[gnu::always_inline]] inline void tangential_update_for(const ContactPair& pair, const ContactKinematics& kin, double shear_modulus,
                                  double damping_coefficient, double tension, ContactHistory& history,
                                  ContactResponse& r) {
  const Vec3& n = kin.normal;
  // While bonded, the area made at h_max stays attached (as far as the bond is
  // intact) and carries the shear, in compression and in tension alike.
  bool bonded = false;
  double f = 0.0, a_t = r.contact_radius;
  if constexpr (can_bond) {
    bonded = history.bond == BondState::intact;
    if (bonded) {
      f = history.bond_strength_fraction();
      a_t = std::max(r.contact_radius, f * history.unloading.contact_radius_max);
    }
  }
  const double k_t = 8.0 * shear_modulus * a_t;
  const double k_old = history.tangential_stiffness;

  Vec3 spring = history.tangential_force;
  if constexpr (rule == TangentialRule::liggghts) {
    spring = k_old > 0 ? Vec3(spring * SpringRescale<rule>::factor(k_old, k_t)) : Vec3::Zero();
    spring -= k_t * kin.tangential_increment;
    spring -= n.dot(spring) * n;
  } else {
    // Rotate with the contact plane (project, keep the magnitude), then let a
    // softer contact carry less but never let a stiffer one add energy.
    const double magnitude2 = spring.squaredNorm();
    if (magnitude2 > 0) {
      const double magnitude = std::sqrt(magnitude2);
      spring -= n.dot(spring) * n;
      const double projected = spring.norm();
      spring = projected > 0 ? Vec3(spring * (magnitude / projected)) : Vec3::Zero();
    }
    spring = k_old > 0 ? Vec3(spring * SpringRescale<rule>::factor(k_old, k_t)) : Vec3::Zero();
    spring -= k_t * kin.tangential_increment;
  }
  Vec3 damping = Vec3::Zero();
  if (damping_coefficient > 0 && k_t > 0)
    damping = -damping_coefficient * std::sqrt(k_t * pair.effective_mass) * kin.tangential_velocity;

  const auto coulomb = [&] {
    if constexpr (rule == TangentialRule::liggghts) return pair.friction * std::abs(r.normal_force);
    else return pair.friction * std::max(r.normal_force, 0.0);
  };
  double cap = coulomb();
  if constexpr (can_bond) {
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
  }
  Vec3 total = spring + damping;
  if constexpr (rule == TangentialRule::liggghts) {
    const double stored2 = spring.squaredNorm();
    if (stored2 > cap * cap) {
      spring *= cap / std::sqrt(stored2);
      total = spring;
      r.sliding = true;
      if (k_t > 0) r.slip_energy = cap * (std::sqrt(stored2) - cap) / k_t;
    }
  } else {
    const double total2 = total.squaredNorm();
    if (total2 > cap * cap) {
      total *= cap / std::sqrt(total2);
      const double stored2 = spring.squaredNorm();
      if (stored2 > cap * cap) {
        spring *= cap / std::sqrt(stored2);  // the spring never holds more than the cap
        if (k_t > 0) r.slip_energy = cap * (std::sqrt(stored2) - cap) / k_t;
      }
      r.sliding = true;
    }
  }
  history.tangential_force = spring;
  history.tangential_stiffness = k_t;
  r.tangential_force = total;
  r.tangential_stiffness = k_t;
  r.tangential_cap = cap;
}

// xi^n for the unloading branch; the Thornton–Ning exponents without log/exp,
// others as exp(n ln xi) with ln xi taken once for both of a step's powers
// (force and radius; the same numbers as taking it for each).
struct BranchPower {
  double xi, ln_xi = std::numeric_limits<double>::quiet_NaN();
  explicit BranchPower(double x) : xi(x) {}
  double operator()(double n) {
    if (n == 1.5) return xi * std::sqrt(xi);
    if (n == 0.5) return std::sqrt(xi);
    if (ln_xi != ln_xi) ln_xi = std::log(xi);  // not yet taken (NaN)
    return std::exp(n * ln_xi);
  }
};

// Normal force, branch and contact radius at approach h; updates h_max, the
// cached branches and the bond. Returns the bond's tension (>= 0).
template <class Normal>
[[gnu::always_inline]] inline double normal_update(const Normal& normal, const ContactPair& pair, double h, ContactHistory& history,
                     ContactResponse& r) {
  const double R_star = pair.effective_radius;
  if constexpr (Normal::retraces_loading && !Normal::can_bond) {
    // Elastic without bonds (Hertz): one curve both ways, only h_max to keep
    // (it tells loading from unloading); no branch cache, no bond.
    if (!(h > 0)) return 0;  // separated
    const LoadingPoint L = normal.loading(h, R_star);
    if (h >= history.h_max) {
      history.h_max = h;
      r.branch = Branch::loading;
    } else {
      r.branch = Branch::unloading;
    }
    r.normal_force = L.force;
    r.contact_radius = L.contact_radius;
    r.normal_stiffness = L.stiffness;
    return 0;
  }
  if (h > 0 && h >= history.h_max) {
    // Virgin loading: extend the history and re-derive the branches of the new h_max.
    const bool grew = h > history.h_max;
    // Pressing a contact beyond its h_max (re-)makes the bond over the whole
    // new area: the envelope grows with it, earlier softening heals, and a
    // bond that broke (in shear during rearrangement, or in tension) is made
    // again. The binder bonds the contact area formed under pressure (Olsson
    // & Larsson 2015, sec. 4: pull-off force ~ contact area at h_max): a
    // contact pressed harder than ever before is pressed into intimate
    // contact over all of a(h), so the binder bond there is new. Below h_max
    // (elastic unloading/reloading) a broken bond stays broken.
    const auto remake_bond = [&](const auto& envelope) {
      if (Normal::can_bond && pair.bonding && grew) {
        history.bond_envelope = envelope();
        history.bond_opening_max = 0;
        if (history.bond_envelope.pull_off_force > 0) history.bond = BondState::intact;
      }
    };
    LoadingPoint L;
    if constexpr (Normal::shares_lookup) {  // one table lookup serves all three (the same numbers)
      const auto p = normal.locate(h, R_star);
      L = normal.loading_at(p, h, R_star);
      history.h_max = h;
      history.unloading = normal.unloading_branch_at(p, h, R_star, L);
      remake_bond([&] { return normal.bond_envelope_at(p, R_star, history.unloading); });
    } else {
      L = normal.loading(h, R_star);
      history.h_max = h;
      history.unloading = normal.unloading_branch(h, R_star, L);
      remake_bond([&] { return normal.bond_envelope(h, R_star, history.unloading); });
    }
    r.branch = Branch::loading;
    r.normal_force = L.force;
    r.contact_radius = L.contact_radius;
    r.normal_stiffness = L.stiffness;
    return 0;
  }
  const UnloadingBranch& U = history.unloading;
  if (history.h_max > 0 && h > U.residual_approach) {
    r.branch = Branch::unloading;
    if constexpr (Normal::retraces_loading) {
      const LoadingPoint L = normal.loading(h, R_star);
      r.normal_force = L.force;
      r.contact_radius = L.contact_radius;
      r.normal_stiffness = L.stiffness;
    } else {
      BranchPower power((h - U.residual_approach) / (U.h_max - U.residual_approach));
      r.normal_force = U.force_max * power(U.force_exponent);
      r.contact_radius = U.contact_radius_max * power(U.radius_exponent);
      r.normal_stiffness = U.force_exponent * r.normal_force / (h - U.residual_approach);
    }
    return 0;
  }
  if (!Normal::can_bond || history.bond != BondState::intact) return 0;  // separated
  const BondResponse b = bond_tension(U.residual_approach - h, history);
  if (b.broke) {
    r.bond_broke = true;
    return 0;
  }
  r.branch = Branch::tension;
  r.normal_force = -b.tension;
  r.normal_stiffness = b.stiffness;
  return b.tension;
}
}  // namespace detail

// Always inlined: the engine's force loop calls it for every touching contact,
// and inlined the response never goes through memory.
template <class Normal>
[[gnu::always_inline]] inline ContactResponse ContactLaw::evaluate_with(const Normal& normal, const ContactPair& pair,
                                                                        const ContactKinematics& kin,
                                                                        ContactHistory& history) const {
  ContactResponse r;
  const double tension = detail::normal_update(normal, pair, kin.approach, history, r);
  if (r.branch == Branch::separated) {
    history.tangential_force.setZero();
    history.tangential_stiffness = 0;
    return r;
  }
  if (damping_coefficient_ > 0) {
    const bool current_stiffness =
        Normal::tangential_rule == TangentialRule::liggghts || r.branch == Branch::loading;
    const double k = current_stiffness ? r.normal_stiffness : history.unloading.elastic_stiffness();
    if (k > 0) r.normal_force += damping_coefficient_ * std::sqrt(k * pair.effective_mass) * kin.approach_rate;
  }
  detail::tangential_update_for<Normal::tangential_rule, Normal::can_bond>(
      pair, kin, normal.effective_shear_modulus(), damping_coefficient_, tension, history, r);
  return r;
}

}  // namespace greenbody::dem
