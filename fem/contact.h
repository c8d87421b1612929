#pragma once
// Contact of the half granule with the rigid flat z = 0 (the symmetry plane of
// a granule pair). Penalty regularisation of the normal contact (step-42 uses
// an active set; the penalty is simpler with a Q2 surface and keeps the
// tangent symmetric): with the gap g = z_deformed >= 0 the nominal pressure
// (per reference area) is p0 = eps_N <-g>, eps_N = penalty * E / l_face (l_face
// the reference length of the boundary face), so the penetration is of order
// p0 l_face / (penalty E); the solver reports max penetration / a.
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

// Contact radius from samples (r_deformed, gap) along the surface, sorted by
// the reference arc position: the outermost zero crossing of the gap,
// linearly interpolated between the last penetrating sample and the next one.
// Returns 0 when nothing penetrates.
double contact_radius(const std::vector<std::pair<double, double>>& r_gap_samples);

}  // namespace greenbody::fem
