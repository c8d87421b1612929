// Issue 3: no volumetric locking with plain Q2 displacements (3x3 Gauss), the
// solver's default element, in the two near-incompressible situations of the
// granule contact.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fem/solver.h"

using namespace greenbody::fem;

namespace {
Parameters pair(const std::string& model, double nu, const std::string& refinement) {
  Parameters p;
  p.geometry.refinement = refinement;
  p.material.model = model;
  p.material.poisson_ratio = nu;
  p.material.yield_stress_Pa = 5e6;  // E / sigma_y = 200, perfectly plastic
  p.material.hardening_modulus_Pa = 0.0;
  p.output.verbose = false;
  return p;
}
}  // namespace

// Plastic flow (isochoric): the mean contact pressure of a sphere on a flat in
// the fully plastic range, omega/omega_c ~ 100 - 250 (Jackson & Green 2005:
// omega_c = (pi C sigma_y / (2 E'))^2 R, C = 1.295 exp(0.736 nu),
// E' = E / (1 - nu^2), omega = h/2), lies between 2.6 and 3.0 sigma_y (the
// issue's verification 4; Johnson 1985, ch. 6: ~2.8 sigma_y). A locking
// element is too stiff in isochoric flow and overshoots it.
TEST(Locking, FullyPlasticMeanContactPressure) {
  Parameters p = pair("j2", 0.3, "medium");
  const double R = p.geometry.radius, E = 1e9, nu = 0.3, sy = 5e6;
  const double C = 1.295 * std::exp(0.736 * nu);
  const double wc = std::pow(M_PI * C * sy / (2.0 * E / (1 - nu * nu)), 2) * R;
  std::vector<double> hs;
  for (double ratio = 100; ratio <= 250 + 1e-9; ratio += 10) hs.push_back(2.0 * ratio * wc / R);
  p.loading.h_values_over_R = hs;
  AxisymmetricSolver s(p);
  s.run();
  double mean = 0;
  for (const auto& c : s.curve()) {
    const double pm = c.F / (M_PI * c.a * c.a) / sy;
    std::printf("  omega/omega_c = %5.1f  h/R = %.4f  F = %.4e N  a/R = %.4f  F/(pi a^2 sigma_y) = %.3f\n",
                0.5 * c.h / wc, c.h / R, c.F, c.a / R, pm);
    mean += pm / static_cast<double>(s.curve().size());
    EXPECT_GT(pm, 2.3);  // single points: the contact edge moves node by node on this mesh
    EXPECT_LT(pm, 3.2);
  }
  std::printf("  mean over the fully plastic range: %.3f sigma_y\n", mean);
  EXPECT_GT(mean, 2.6);
  EXPECT_LT(mean, 3.0);
}

// Near-incompressible elasticity: Hertz F ~ E* = E / (2 (1 - nu^2)), so
// F(nu = 0.49) / F(nu = 0.3) = (1 - 0.09) / (1 - 0.2401) = 1.1975 at equal h.
// The ratio cancels most of the discretisation error of the small contact; a
// locking element stiffens as nu -> 0.5 and raises it.
TEST(Locking, NearIncompressibleElasticPairFollowsHertzScaling) {
  double F[2];
  const double nus[2] = {0.3, 0.49};
  for (int k = 0; k < 2; ++k) {
    Parameters p = pair("elastic", nus[k], "coarse");
    p.geometry.pole_refinements = 2;
    p.loading.h_values_over_R = {0.005, 0.01};
    AxisymmetricSolver s(p);
    s.run();
    F[k] = s.curve().back().F;
  }
  const double hertz = (1 - 0.3 * 0.3) / (1 - 0.49 * 0.49);
  std::printf("  h/R = 0.01: F(nu=0.3) = %.5e N, F(nu=0.49) = %.5e N, ratio %.4f, Hertz %.4f (%.2f %%)\n", F[0],
              F[1], F[1] / F[0], hertz, 100 * (F[1] / F[0] / hertz - 1));
  EXPECT_NEAR(F[1] / F[0] / hertz, 1.0, 0.02);
}
