#pragma once
// Contact of the half granule with the rigid flat z = 0 (the symmetry plane of
// a granule pair). Penalty regularisation of the normal contact (step-42 uses
// an active set; the penalty is simpler with a Q2 surface and keeps the
// tangent symmetric): with the gap g = z_deformed >= 0 the nominal pressure
// (per reference area) is p0 = eps_N <-g>, eps_N = penalty * E / l_face (l_face
// the reference length of the boundary face), so the penetration is of order
// p0 l_face / (penalty E); the solver reports max penetration / a.
#include <cmath>
#include <utility>
#include <vector>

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

// Contact radius from samples (r_deformed, gap) along the surface, sorted by
// the reference arc position: the outermost zero crossing of the gap,
// linearly interpolated between the last penetrating sample and the next one.
// Returns 0 when nothing penetrates.
double contact_radius(const std::vector<std::pair<double, double>>& r_gap_samples);

}  // namespace greenbody::fem
