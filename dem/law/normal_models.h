#pragma once
// Normal contact models: the branch functions of one contact law family.
//
// A normal model answers three questions, everything else (which branch is
// active, history, bond damage, tangential force, damping) is shared in
// contact_law.h, so the families differ only here:
//   loading(h, R*)                 virgin loading F_L(h), a_L(h), dF_L/dh
//   unloading_branch(h_max, R*, L) the elastic branch through (h_max, F_L(h_max))
//   bond_envelope(h_max, R*, U)    pull-off force, work of separation, shear strength
// All three are pure functions of their arguments, so a contact caches the last
// two in its history and recomputes them only while h_max grows.
#include <cmath>

#include "dem/law/contact.h"

namespace greenbody::dem {

// Elastic constants of a pair of identical granules (a wall is the same
// material, DESIGN.md): E* = E / (2(1 - nu^2)), G* = G / (2(2 - nu)), with
// G = E / (2(1 + nu)) (Johnson 1985, eqs. 4.22 and 7.11 summed over both bodies).
struct ElasticConstants {
  double youngs_modulus = 0;
  double poisson_ratio = 0;
  double effective_modulus() const { return youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio)); }
  double effective_shear_modulus() const {
    return youngs_modulus / (4.0 * (1.0 + poisson_ratio) * (2.0 - poisson_ratio));
  }
};

struct LoadingPoint {
  double force = 0;           // F_L [N]
  double contact_radius = 0;  // a_L [m]
  double stiffness = 0;       // dF_L/dh [N/m]
};

// Work of separation W for a bond of pull-off force F_b: the envelope is linear
// to the peak and linear back to zero, so W = F_b s_fail / 2. A work smaller
// than F_b s_peak (s_fail < 2 s_peak) would make the softening steeper than the
// elastic rise, down to a vertical drop; we keep s_fail >= 2 s_peak (softening
// slope >= -k), which raises W to F_b s_peak in that case (also for G_b = 0).
// A bond needs F_b > 0: without tensile strength there is no bond, whatever
// its shear strength.
BondEnvelope make_bond_envelope(double pull_off_force, double work_of_separation,
                                double tangential_strength, const UnloadingBranch& unloading);

// --------------------------------------------------------------------------
// Hertz (1882) elastic contact: F = (4/3) E* sqrt(R*) h^{3/2}, a = sqrt(R* h)
// (Johnson 1985, eqs. 4.22–4.23). Unloading retraces loading; no bond.
class HertzNormal {
 public:
  static constexpr TangentialRule tangential_rule = TangentialRule::liggghts;
  static constexpr bool retraces_loading = true;  // elastic: unloading = loading
  static constexpr bool can_bond = false;         // bond_envelope() is always empty
  static constexpr bool shares_lookup = false;   // no table (see TabulatedNormal)
  explicit HertzNormal(ElasticConstants elastic)
      : elastic_(elastic),
        E_star_(elastic.effective_modulus()),
        G_star_(elastic.effective_shear_modulus()) {}
  const ElasticConstants& elastic() const { return elastic_; }
  double effective_modulus() const { return E_star_; }
  double effective_shear_modulus() const { return G_star_; }

  LoadingPoint loading(double h, double R_star) const {
    const double a = std::sqrt(R_star * h);
    return {4.0 / 3.0 * E_star_ * a * h, a, 2.0 * E_star_ * a};
  }
  UnloadingBranch unloading_branch(double h_max, double /*R_star*/, const LoadingPoint& L) const {
    UnloadingBranch U;
    U.h_max = h_max;
    U.residual_approach = 0;
    U.force_max = L.force;
    U.contact_radius_max = L.contact_radius;
    U.force_exponent = 1.5;
    U.radius_exponent = 0.5;
    return U;
  }
  BondEnvelope bond_envelope(double, double, const UnloadingBranch&) const { return {}; }

 private:
  ElasticConstants elastic_;
  double E_star_, G_star_;
};

// --------------------------------------------------------------------------
// Elastic–plastic adhesive preset built from published relations:
//  * loading: Hertz while its force is below the fully plastic one, then
//    Storåkers et al. (1997, 1999) F_S = p_y pi a^2 with a^2 = 2 c^2 R* h,
//    c^2 = 1.43 and the mean contact pressure p_y = 3 sigma_y (Tabor 1951).
//    F_L = min(F_Hertz, F_S) is continuous. The contact radius follows from
//    the mean pressure, a^2 = F_L / (pi min(p_Hertz, p_y)), continuous too:
//    Hertz's a^2 = R* h until p_Hertz reaches p_y, Storåkers' beyond h_y.
//  * unloading: Thornton & Ning (1998) elastic unloading of the flattened
//    contact, F = (4/3) E* sqrt(R_p) (h - h_r)^{3/2} with the radius R_p and
//    h_r fixed by (h_max, F_max, a_max): h_max - h_r = 3 F_max / (4 E* a_max),
//    i.e. xi-power law with n = 3/2, a = a_max xi^{1/2}.
//  * bond: pull-off F_b = sigma_b pi a_max^2 (bond strength times the contact
//    area made at h_max, Olsson & Larsson 2015 sec. 4), work of separation
//    G_b pi a_max^2, tangential bond strength tau_b pi a_max^2.
struct ElasticPlasticAdhesiveParameters {
  double youngs_modulus_Pa = 1.0e9;
  double poisson_ratio = 0.3;
  double yield_stress_Pa = 5.0e6;
  double hardness_factor = 3.0;         // p_y / sigma_y
  double plastic_radius_factor = 1.43;  // c^2 in a^2 = 2 c^2 R* h
  double bond_strength_Pa = 0.8e6;      // sigma_b
  double bond_energy_J_per_m2 = 0.2;    // G_b
  double tangential_bond_strength_Pa = 0.8e6;  // tau_b
};

class ElasticPlasticAdhesiveNormal {
 public:
  static constexpr TangentialRule tangential_rule = TangentialRule::dissipative;
  static constexpr bool retraces_loading = false;
  static constexpr bool can_bond = true;
  static constexpr bool shares_lookup = false;
  explicit ElasticPlasticAdhesiveNormal(const ElasticPlasticAdhesiveParameters& p);
  const ElasticConstants& elastic() const { return elastic_; }
  double effective_shear_modulus() const { return G_star_; }
  const ElasticPlasticAdhesiveParameters& parameters() const { return p_; }

  LoadingPoint loading(double h, double R_star) const {
    const double root = std::sqrt(R_star * h);
    const double F_hertz = 4.0 / 3.0 * E_star_ * root * h;
    const double F_plastic = plastic_pressure_ * M_PI * 2.0 * p_.plastic_radius_factor * R_star * h;
    const double p_hertz = 4.0 * E_star_ / (3.0 * M_PI) * std::sqrt(h / R_star);
    LoadingPoint L;
    if (F_hertz <= F_plastic) {
      L.force = F_hertz;
      L.stiffness = 1.5 * F_hertz / h;
    } else {
      L.force = F_plastic;
      L.stiffness = F_plastic / h;
    }
    // a^2 = F / (pi p_mean): a ~ h^{1/2} where p_mean is Hertz's or p_y, and
    // a ~ h^{3/4} in between (Hertz force at p_mean = p_y).
    L.contact_radius = std::sqrt(L.force / (M_PI * std::min(p_hertz, plastic_pressure_)));
    return L;
  }
  UnloadingBranch unloading_branch(double h_max, double /*R_star*/, const LoadingPoint& L) const {
    UnloadingBranch U;
    U.h_max = h_max;
    U.force_max = L.force;
    U.contact_radius_max = L.contact_radius;
    // h_max - h_r <= h_max because a_max^2 >= R* h_max wherever F <= F_Hertz.
    U.residual_approach = std::max(0.0, h_max - 3.0 * L.force / (4.0 * E_star_ * L.contact_radius));
    U.force_exponent = 1.5;
    U.radius_exponent = 0.5;
    return U;
  }
  BondEnvelope bond_envelope(double, double, const UnloadingBranch& U) const {
    const double area = M_PI * U.contact_radius_max * U.contact_radius_max;
    return make_bond_envelope(p_.bond_strength_Pa * area, p_.bond_energy_J_per_m2 * area,
                              p_.tangential_bond_strength_Pa * area, U);
  }

 private:
  ElasticPlasticAdhesiveParameters p_;
  ElasticConstants elastic_;
  double E_star_, G_star_;
  double plastic_pressure_;  // p_y = hardness_factor * sigma_y
};

}  // namespace greenbody::dem
