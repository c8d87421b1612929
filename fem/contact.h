#pragma once
// Contact of the half granule with the rigid flat z = 0 (the symmetry plane of
// a granule pair). Penalty regularisation of the normal contact (step-42 uses
// an active set; the penalty is simpler with a Q2 surface and keeps the
// tangent symmetric): with the gap g = z_deformed >= 0 the nominal pressure
// (per reference area) is p0 = eps_N <-g>, eps_N = penalty * E / l_face (l_face
// the reference length of the boundary face), so the penetration is of order
// p0 l_face / (penalty E); the solver reports max penetration / a.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "fem/material/dual.h"

namespace greenbody::fem {

struct ContactState {
  double gap = 0.0;       // m (negative = penetration)
  double pressure = 0.0;  // nominal, Pa
  double stiffness = 0.0; // d pressure / d(-gap), Pa/m
  bool active = false;
};

inline ContactState penalty_contact(double gap, double eps_n) {
  ContactState s;
  s.gap = gap;
  if (gap < 0.0) {
    s.active = true;
    s.pressure = -eps_n * gap;
    s.stiffness = eps_n;
  }
  return s;
}

// Coulomb friction on the rigid flat (contact.kind = "plate"), penalty
// regularised stick with a return mapping per contact quadrature point
// (Wriggers, Computational Contact Mechanics, 2nd ed. 2006, sec. 5.2.3; the
// plastic-slip analogue of the J2 radial return). Axisymmetry leaves one
// tangential direction, r. History: the anchor, i.e. the radial position on
// the plate the point sticks to. With x_r the current radial position,
//   trial traction  t_tr = -eps_T (x_r - anchor),
//   stick if |t_tr| <= mu p:  t = t_tr,
//   slip otherwise:          t = mu p sign(t_tr), anchor <- x_r + t / eps_T.
// t is the radial nominal traction on the granule; the derivatives are those
// of this algorithm (consistent tangent; in slip d t / d u_z = -mu sign eps_N,
// which makes the structural tangent non-symmetric).
struct FrictionState {
  double traction = 0.0;  // nominal, Pa (radial, on the granule)
  double d_traction_d_ur = 0.0, d_traction_d_uz = 0.0;  // Pa/m
  double anchor = 0.0;    // updated anchor, m
  bool slip = false;
};

inline FrictionState coulomb_friction(double x_r, double anchor, const ContactState& normal, double eps_n,
                                      double eps_t, double mu) {
  FrictionState f;
  f.anchor = anchor;
  if (!normal.active || !(mu > 0.0)) return f;  // mu = 0: exactly the frictionless contact
  const double t_tr = -eps_t * (x_r - anchor);
  const double limit = mu * normal.pressure;
  if (std::abs(t_tr) <= limit) {
    f.traction = t_tr;
    f.d_traction_d_ur = -eps_t;
    return f;
  }
  const double sign = t_tr > 0.0 ? 1.0 : -1.0;
  f.slip = true;
  f.traction = sign * limit;
  f.d_traction_d_uz = -sign * mu * eps_n;  // p = -eps_N g, g = Z + u_z
  f.anchor = x_r + f.traction / eps_t;
  return f;
}

// Bonded contact (issue 4 part 1): on unloading of a granule pair, the
// surface inside the contact radius a_max at h_max (bonded_fractions below)
// stays bonded to the symmetry plane through a bilinear cohesive traction-separation law with
// irreversible damage (Camanho & Davila 2002, NASA/TM-2002-211737; the
// intrinsic law of Tvergaard & Hutchinson 1992 with a linear softening).
// Opening: Delta = 2 g (both granules open by g from the plane), g > 0.
//   t(Delta) = k0 Delta                               Delta <= Delta_0
//            = sigma_b (Delta_f - Delta)/(Delta_f - Delta_0)   Delta_0 < Delta < Delta_f
//            = 0                                      Delta >= Delta_f (broken)
// k0 = eps_N / 2, so dt/dg = eps_N: the bond is exactly as stiff as the
// penalty contact it continues; Delta_0 = sigma_b / k0, Delta_f = 2 G_b / sigma_b
// so that the work of separation of the interface is int t dDelta = G_b.
// Damage is irreversible: kappa = max Delta of the accepted states; below it
// the bond unloads along the secant t = t_env(kappa) Delta / kappa. In
// compression (g < 0) a bonded point is the penalty contact of
// penalty_contact(). The nominal pressure (per reference area, like the
// penalty) is -area_ratio * t: area_ratio = deformed / reference area of the
// surface element at bonding, so the bond acts per area made in contact.
// frozen: the damage is held at kappa_old (secant, no softening); used by the
// fixed-approach relaxation through an unstable crack jump (load_program.cpp).
struct CohesiveLaw {
  double strength = 0.0;           // sigma_b, Pa (0: no bond)
  double separation_energy = 0.0;  // G_b, J/m^2
  double k0 = 0.0;                 // Pa/m, on Delta
  double delta_0() const { return strength / k0; }
  double delta_f() const { return 2.0 * separation_energy / strength; }
  // Envelope t_env(Delta) and its slope.
  std::pair<double, double> envelope(double delta) const {
    const double d0 = delta_0(), df = delta_f();
    if (delta <= d0) return {k0 * delta, k0};
    if (delta >= df) return {0.0, 0.0};
    const double slope = -strength / (df - d0);
    return {strength + slope * (delta - d0), slope};
  }
};

struct BondState {
  double kappa = 0.0;  // updated largest opening Delta, m
  bool broken = false; // kappa >= Delta_f
  bool softening = false;
};

// gap_at_bonding >= 0: a point bonded inside the contact radius that was not
// penetrating at h_max (form_bonds: the edge of the contact between the last
// penetrating quadrature point and the interpolated zero of the gap); its
// bond is made stress-free there, the opening counts from that gap.
// opening_factor: Delta per unit opening gap, 2 on the symmetry plane of a
// pair (both granules open by g), 1 on a rigid plate (the plate stays put).
// The normal side of a bonded point that is closed (gap at or below its gap
// at bonding) or broken: the penalty contact of penalty_contact(); an intact
// bond stays attached (active) even where the penalty carries nothing. One
// rule for the normal-only (bonded_contact) and the mixed-mode bond
// (mixed_bonded_contact).
inline ContactState closed_or_broken_bond(double gap, double eps_n, bool broken) {
  ContactState s = penalty_contact(gap, eps_n);
  s.active = s.active || !broken;
  return s;
}

inline ContactState bonded_contact(double gap, double eps_n, const CohesiveLaw& law, double area_ratio,
                                   double kappa_old, bool frozen, BondState& b, double gap_at_bonding = 0.0,
                                   double opening_factor = 2.0) {
  b.kappa = kappa_old;
  b.broken = kappa_old >= law.delta_f();
  const double opening_gap = gap - gap_at_bonding;
  if (opening_gap <= 0.0 || b.broken) return closed_or_broken_bond(gap, eps_n, b.broken);
  ContactState s;
  s.gap = gap;
  s.active = true;
  const double delta = opening_factor * opening_gap;
  double t = 0.0, dt = 0.0;  // t(Delta), dt/dDelta
  if (delta >= kappa_old && !frozen) {
    const auto e = law.envelope(delta);
    t = e.first;
    dt = e.second;
    b.kappa = delta;
    b.softening = delta > law.delta_0();
    b.broken = delta >= law.delta_f();
    s.active = !b.broken;
  } else if (kappa_old <= law.delta_0()) {
    t = law.k0 * delta;
    dt = law.k0;
    if (frozen) b.kappa = std::max(kappa_old, delta);
  } else {
    const double secant = law.envelope(kappa_old).first / kappa_old;
    t = secant * delta;
    dt = secant;
    if (frozen) b.kappa = std::max(kappa_old, delta);
  }
  s.pressure = -area_ratio * t;
  s.stiffness = opening_factor * area_ratio * dt;  // d p / d(-g)
  return s;
}

// Mixed-mode bond (optional tangential strength, bond.tangential_strength_Pa
// > 0): the bilinear law of CohesiveLaw in the effective opening, after
// Camanho & Davila 2002 (NASA/TM-2002-211737), with one damage variable d for
// both modes. Openings: Delta_n (normal, > 0 opening; <Delta_n> its positive
// part) and Delta_s (tangential, relative slip of the two bonded surfaces),
// the same initial stiffness k0 for both (Camanho & Davila: one penalty; no
// measured shear/normal stiffness ratio of a binder bridge to use instead):
//   lambda = sqrt(<Delta_n>^2 + Delta_s^2),  B = Delta_s^2 / lambda^2 (shear share;
//            B = 1 in compression),
//   onset, quadratic criterion (t_n/sigma_b)^2 + (t_s/tau_b)^2 = 1 on k0 Delta:
//            lambda_0 = ((1 - B)/Delta_0n^2 + B/Delta_0s^2)^(-1/2),
//            Delta_0n = sigma_b/k0, Delta_0s = tau_b/k0,
//   propagation, Benzeggagh & Kenane 1996 (Compos. Sci. Technol. 56, 439):
//            G_c(B) = G_Ic + (G_IIc - G_Ic) B^eta, lambda_f = 2 G_c / (k0 lambda_0),
//   damage on the envelope d = lambda_f (lambda - lambda_0) / (lambda (lambda_f - lambda_0)),
//   d = max(d_old, d(lambda, B)) (irreversible; the damage, not lambda_max, is the
//            history, so a change of mode mix never heals a bond: Turon et al.
//            2006, NASA/TM-2004-213277),
//   t_n = (1 - d) k0 <Delta_n>,  t_s = (1 - d) k0 Delta_s.
// Why B-K and not the power law: B-K is the criterion Camanho & Davila
// recommend (it fitted the mixed-mode bending data of AS4/PEEK over the whole
// range, where the power law needs a different exponent at each end), it is
// exact at both pure modes and lambda_f stays in closed form. eta = 1.45 is
// their AS4/PEEK value; no mixed-mode data exist for granule binder bridges.
// Along a proportional path the work of separation is G_c(B) (triangle
// 0.5 k0 lambda_0 lambda_f); pure mode I is CohesiveLaw (lambda_0 = Delta_0,
// lambda_f = Delta_f). In compression (<Delta_n> = 0) the normal part is the
// penalty contact (bonded_contact) and the tangential bond acts in pure mode II
// while d < 1. frozen: d is held at d_old (secant, as CohesiveLaw).
inline constexpr double kBenzeggaghKenaneExponent = 1.45;

struct MixedModeCohesiveLaw {
  double normal_strength = 0.0;   // sigma_b, Pa
  double shear_strength = 0.0;    // tau_b, Pa (> 0)
  double normal_energy = 0.0;     // G_Ic = G_b, J/m^2
  double shear_energy = 0.0;      // G_IIc, J/m^2
  double k0 = 0.0;                // Pa/m, on Delta_n and on Delta_s
  double eta = kBenzeggaghKenaneExponent;
  double fracture_energy(double B) const {
    return normal_energy + (shear_energy - normal_energy) * (B > 0.0 ? std::pow(B, eta) : 0.0);
  }
  double lambda_0(double B) const {
    const double d0n = normal_strength / k0, d0s = shear_strength / k0;
    return 1.0 / std::sqrt((1.0 - B) / (d0n * d0n) + B / (d0s * d0s));
  }
  double lambda_f(double B) const { return 2.0 * fracture_energy(B) / (k0 * lambda_0(B)); }
  // Envelope damage at the openings (Delta_n already its positive part), any
  // scalar type (double, or Dual for the consistent tangent).
  template <class T>
  T envelope_damage(const T& dn, const T& ds) const;
};

namespace detail {
inline double bk_power(double B, double eta) { return B > 0.0 ? std::pow(B, eta) : 0.0; }
template <int N>
Dual<N> bk_power(const Dual<N>& B, double eta) {  // eta >= 1: the slope at B = 0 is 0
  return B.v > 0.0 ? chain(B, std::pow(B.v, eta), eta * std::pow(B.v, eta - 1.0)) : Dual<N>(0.0);
}
}  // namespace detail

template <class T>
T MixedModeCohesiveLaw::envelope_damage(const T& dn, const T& ds) const {
  using std::sqrt;
  const T lambda2 = dn * dn + ds * ds;
  if (value_of(lambda2) <= 0.0) return T(0.0);
  const T B = ds * ds / lambda2;
  const double d0n = normal_strength / k0, d0s = shear_strength / k0;
  const T l0 = 1.0 / sqrt((1.0 - B) / (d0n * d0n) + B / (d0s * d0s));
  const T Gc = normal_energy + (shear_energy - normal_energy) * detail::bk_power(B, eta);
  const T lf = 2.0 * Gc / (k0 * l0);
  const T lambda = sqrt(lambda2);
  if (value_of(lambda) <= value_of(l0)) return T(0.0);
  if (value_of(lambda) >= value_of(lf)) return T(1.0);
  return lf * (lambda - l0) / (lambda * (lf - l0));
}

// Interface tractions of the mixed-mode bond and their derivatives with
// respect to the openings (consistent tangent, including the cross terms of
// the shared damage).
struct MixedBondResponse {
  double t_n = 0.0, t_s = 0.0;  // Pa per area at bonding: t_n > 0 tensile, t_s along +Delta_s
  double dtn_dn = 0.0, dtn_ds = 0.0, dts_dn = 0.0, dts_ds = 0.0;  // Pa/m
  double damage = 0.0;     // updated d
  double overshoot = 0.0;  // d(lambda, B) - d_old of this opening (> 0: a frozen state violates the law)
  bool broken = false;     // d = 1
  bool softening = false;  // d > 0
};

inline MixedBondResponse mixed_mode_bond(const MixedModeCohesiveLaw& law, double delta_n, double delta_s,
                                         double d_old, bool frozen) {
  MixedBondResponse r;
  r.damage = d_old;
  if (d_old >= 1.0) {
    r.broken = true;
    return r;
  }
  using D = Dual<2>;
  const bool open = delta_n > 0.0;
  const D dn = open ? D::variable(delta_n, 0) : D(0.0);
  const D ds = D::variable(delta_s, 1);
  const D d_env = law.envelope_damage(dn, ds);
  r.overshoot = d_env.v - d_old;
  const D d = (!frozen && d_env.v > d_old) ? d_env : D(d_old);
  r.damage = d.v;
  r.broken = d.v >= 1.0;
  r.softening = d.v > 0.0;
  if (r.broken) return r;
  const D tn = (1.0 - d) * law.k0 * dn, ts = (1.0 - d) * law.k0 * ds;
  r.t_n = tn.v;
  r.t_s = ts.v;
  r.dtn_dn = tn.d[0];
  r.dtn_ds = tn.d[1];
  r.dts_dn = ts.d[0];
  r.dts_ds = ts.d[1];
  return r;
}

// A point bonded to the plate through the mixed-mode law: the nominal
// traction vector on the granule, radial t_r and normal pressure p (as
// bonded_contact, per reference area: area_ratio times the interface
// traction), and its consistent 2x2 tangent D[a][b] = d t_a / d u_b with
// a, b = 0 (r), 1 (z). Openings: Delta_n = opening_factor (gap -
// gap_at_bonding) (gap = Z + u_z), Delta_s = slip = x_r - x_r at bonding
// (d/du_r = 1). Closed (Delta_n <= 0) or broken, the normal side is
// closed_or_broken_bond(), the rule of bonded_contact; the tangential bond
// acts in pure mode II until it breaks (d = 1), then t_r = 0 (friction, if
// any, is the caller's, on the penalty contact).
struct MixedBondedContact {
  ContactState normal;           // p = normal.pressure, normal.stiffness = d p / d(-g)
  double traction = 0.0;         // t_r, nominal radial traction on the granule, Pa
  double D[2][2] = {{0.0, 0.0}, {0.0, 0.0}};  // d (t_r, p) / d (u_r, u_z), Pa/m
  MixedBondResponse bond;        // interface tractions, updated damage, broken / softening
};

inline MixedBondedContact mixed_bonded_contact(double gap, double slip, double eps_n,
                                               const MixedModeCohesiveLaw& law, double area_ratio, double d_old,
                                               bool frozen, double gap_at_bonding, double opening_factor) {
  MixedBondedContact c;
  const double opening_gap = gap - gap_at_bonding;
  const MixedBondResponse& mb = c.bond = mixed_mode_bond(law, opening_factor * opening_gap, slip, d_old, frozen);
  ContactState& s = c.normal;
  if (opening_gap <= 0.0 || mb.broken) {
    s = closed_or_broken_bond(gap, eps_n, mb.broken);
  } else {
    s.gap = gap;
    s.active = true;
    s.pressure = -area_ratio * mb.t_n;
    s.stiffness = opening_factor * area_ratio * mb.dtn_dn;
    c.D[1][0] = -area_ratio * mb.dtn_ds;
  }
  if (!mb.broken) {
    c.traction = -area_ratio * mb.t_s;
    c.D[0][0] = -area_ratio * mb.dts_ds;
    c.D[0][1] = -area_ratio * opening_factor * mb.dts_dn;
  }
  c.D[1][1] = -s.stiffness;
  return c;
}

// Bonded fraction of each face quadrature point (form_bonds): the fraction of
// the point's share of the face, the parameter interval [c_{q-1}, c_q] of the
// cumulative weights, whose deformed radius r(s) is <= a, with r(s) linear
// between the points (s_q, r_q) and extrapolated beyond the end points. Why:
// the bonded area is the contact area pi a^2 of the interpolated contact
// radius a, not the set of quadrature points that happen to penetrate (on a
// medium mesh those ended 7-9 % inside a), so the edge face bonds the part of
// it inside a and its cohesive traction is weighted by that fraction.
// s, w: the face quadrature (points sorted, weights summing to 1), r: the
// deformed radii at them. Returns the fractions in [0, 1].
inline std::vector<double> bonded_fractions(const std::vector<double>& s, const std::vector<double>& w,
                                            const std::vector<double>& r, double a) {
  const std::size_t n = s.size();
  std::vector<double> f(n, 0.0);
  if (n == 0) return f;
  const auto r_at = [&](double x) {  // piecewise-linear interpolant of r, linear beyond the ends
    if (n == 1) return r[0];
    std::size_t k = 0;
    while (k + 2 < n && x > s[k + 1]) ++k;
    return r[k] + (r[k + 1] - r[k]) * (x - s[k]) / (s[k + 1] - s[k]);
  };
  // measure of {x in [x0, x1] : r(x) <= a} on a piece where r is linear
  const auto inside = [&](double x0, double x1) {
    const double r0 = r_at(x0), r1 = r_at(x1);
    if (r0 <= a && r1 <= a) return x1 - x0;
    if (r0 > a && r1 > a) return 0.0;
    const double x = x0 + (a - r0) / (r1 - r0) * (x1 - x0);
    return r0 <= a ? x - x0 : x1 - x;
  };
  double c0 = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    const double c1 = c0 + w[q];
    double m = 0.0, x = c0;
    for (std::size_t k = 0; k < n; ++k)  // split at the interpolation nodes inside the interval
      if (s[k] > x && s[k] < c1) {
        m += inside(x, s[k]);
        x = s[k];
      }
    m += inside(x, c1);
    f[q] = std::clamp(m / w[q], 0.0, 1.0);
    c0 = c1;
  }
  return f;
}

// Contact radius from samples (r_deformed, gap) along the surface, sorted by
// the reference arc position: the outermost zero crossing of the gap,
// linearly interpolated between the last penetrating sample and the next one.
// Returns 0 when nothing penetrates.
double contact_radius(const std::vector<std::pair<double, double>>& r_gap_samples);

}  // namespace greenbody::fem
