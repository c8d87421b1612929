#pragma once
// The homogeneous cylinder test of issue 3, verification 2, shared by the J2
// (tests/fem/test_cylinder.cpp) and porous (tests/fem/test_porous.cpp) checks:
// a cylinder R0 = H0 = 50 µm (coarse mesh) between frictionless plates to 50 %
// height reduction. The field is homogeneous, hence exactly representable by
// Q2, so force and radius must match the analytical solution to the Newton
// tolerance. Also the linear-hardening material both files use.
#include <algorithm>
#include <cmath>
#include <string>

#include "fem/parameters.h"
#include "fem/solver.h"

namespace greenbody::fem::fixtures {

// `model` (j2 or deshpande_fleck, with that model's other keys at their
// defaults) with linear hardening: E, nu, sigma_y0, H.
inline MaterialParameters linear_hardening(const std::string& model, double E, double nu, double Y0, double H) {
  MaterialParameters m;
  m.model = model;
  m.youngs_modulus_Pa = E;
  m.poisson_ratio = nu;
  m.yield_stress_Pa = Y0;
  m.hardening = "linear";
  m.hardening_modulus_Pa = H;
  return m;
}

// The cylinder compressed to h = 0.5 H0 in 10 steps, no unloading, a Newton
// tolerance tight enough for 1e-6 checks; the material as linear_hardening.
inline Parameters cylinder_compression(const std::string& model, double E, double nu, double Y0, double H) {
  Parameters p;
  p.geometry.geometry = "cylinder";
  p.geometry.radius = 50e-6;
  p.geometry.cylinder_height = 50e-6;
  p.geometry.refinement = "coarse";
  p.material = linear_hardening(model, E, nu, Y0, H);
  p.loading.h_max_over_R = 0.5;  // h = 0.5 H0: 50 % height reduction
  p.loading.load_steps = 10;
  p.loading.unload = false;
  p.loading.residual_tolerance = 1e-10;
  return p;
}

// The largest |r / radius - 1| of the deformed outer radius at z = 0, H0/4 and
// H0/2 (homogeneous: the same at every height).
inline double largest_radius_error(const AxisymmetricSolver& s, double H0, double radius) {
  double worst = 0;
  for (double z : {0.0, 0.25 * H0, 0.5 * H0}) worst = std::max(worst, std::abs(s.deformed_radius_at(z) / radius - 1));
  return worst;
}

}  // namespace greenbody::fem::fixtures
