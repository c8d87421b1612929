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
//                         broken at s_fail (irreversible; secant unloading once damaged)
//   otherwise             separated, F = 0
// Tangential: k_t = 8 G* a (Mindlin 1949), the stored spring force rescaled by
// k_t/k_t_old when a changes (equivalent to storing the shear displacement, as
// LIGGGHTS's `tangential history` does), capped at mu max(F_N, 0) plus, while
// bonded, F_tb sqrt(1 - (T/F_b)^2). Exceeding the bonded cap breaks the bond
// (combined normal/shear criterion, an ellipse in (T/F_b, F_T/F_tb)).
// The shear spring stores the energy k_t xi^2/2 (xi = |F_T|/k_t); as k_t
// depends on h through a, the normal force carries the matching term
// (xi^2/2) dk_t/dh, which makes elastic normal/tangential cycles conservative
// (without it, stiffness rescaling can create energy in a closed cycle).
// Damping: LIGGGHTS's restitution-based viscous damping (Tsuji et al. 1992 as
// set in LIGGGHTS `model hertz`): gamma = 2 sqrt(5/6) |beta| sqrt(k m*),
// beta = ln e / sqrt(ln^2 e + pi^2), with k = dF_N/dh (normal) and k_t (tangential).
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

 private:
  NormalModel normal_;
  DampingParameters damping_;
  double damping_coefficient_;
};

// --------------------------------------------------------------------------
namespace detail {
// Tension carried by a bond at opening s (> 0), with irreversible softening:
// past the peak the largest opening reached is remembered and the bond unloads
// along the secant to the origin. Returns {tension, secant or tangent stiffness}.
struct BondResponse {
  double tension = 0, stiffness = 0, intact_fraction = 1;
  bool broke = false;
};
BondResponse bond_tension(double opening, ContactHistory& history);

void tangential_update(const ContactPair& pair, const ContactKinematics& kinematics,
                       double shear_modulus, double damping_coefficient, ContactHistory& history,
                       ContactResponse& response, double bonded_radius, double tension);
}  // namespace detail

template <class Normal>
ContactResponse ContactLaw::evaluate_with(const Normal& normal, const ContactPair& pair,
                                          const ContactKinematics& kin, ContactHistory& history) const {
  ContactResponse r;
  const double h = kin.approach;
  const double R_star = pair.effective_radius;
  double tension = 0;
  double bonded_radius = 0;

  if (h > 0 && h >= history.h_max) {
    // Virgin loading: extend the history and re-derive the branches of the new h_max.
    const LoadingPoint L = normal.loading(h, R_star);
    history.h_max = h;
    history.unloading = normal.unloading_branch(h, R_star, L);
    if (pair.bonding && history.bond != BondState::broken) {
      // Pressing an intact bond beyond its h_max re-makes the contact over the
      // whole new area: the envelope grows with it and earlier softening is healed.
      history.bond_envelope = normal.bond_envelope(h, R_star, history.unloading);
      history.bond_opening_max = 0;
      if (history.bond == BondState::none && history.bond_envelope.pull_off_force > 0)
        history.bond = BondState::intact;
    }
    r.branch = Branch::loading;
    r.normal_force = L.force;
    r.contact_radius = L.contact_radius;
    r.normal_stiffness = L.stiffness;
    r.contact_radius_slope = L.radius_slope;
  } else if (history.h_max > 0 && h > history.unloading.residual_approach) {
    const UnloadingBranch& U = history.unloading;
    const double span = U.h_max - U.residual_approach;
    const double ln_xi = std::log((h - U.residual_approach) / span);
    r.branch = Branch::unloading;
    r.normal_force = U.force_max * std::exp(U.force_exponent * ln_xi);
    r.contact_radius = U.contact_radius_max * std::exp(U.radius_exponent * ln_xi);
    r.normal_stiffness = U.force_exponent * r.normal_force / (h - U.residual_approach);
    r.contact_radius_slope = U.radius_exponent * r.contact_radius / (h - U.residual_approach);
  } else if (history.bond == BondState::intact) {
    const auto b = detail::bond_tension(history.unloading.residual_approach - h, history);
    if (b.broke) {
      r.bond_broke = true;
      r.branch = Branch::separated;
    } else {
      r.branch = Branch::tension;
      r.normal_force = -b.tension;
      r.normal_stiffness = b.stiffness;
      tension = b.tension;
      bonded_radius = b.intact_fraction * history.unloading.contact_radius_max;
    }
  }
  // A bonded contact keeps the area made at h_max attached while it is in
  // compression too, so its shear stiffness uses that area.
  if (history.bond == BondState::intact && r.branch == Branch::unloading)
    bonded_radius = history.unloading.contact_radius_max;

  if (r.branch == Branch::separated) {
    history.tangential_force.setZero();
    history.tangential_stiffness = 0;
    return r;
  }
  if (damping_coefficient_ > 0 && r.normal_stiffness > 0)
    r.normal_force += damping_coefficient_ * std::sqrt(r.normal_stiffness * pair.effective_mass) * kin.approach_rate;

  detail::tangential_update(pair, kin, normal.elastic().effective_shear_modulus(), damping_coefficient_,
                            history, r, bonded_radius, tension);
  return r;
}

}  // namespace greenbody::dem
