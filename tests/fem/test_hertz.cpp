// Issue 3, verification 1: elastic pair against Hertz,
// E = 1 GPa, nu = 0.3, R = 50 um, h/R = 0.001 ... 0.005.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "fem/solver.h"

using namespace greenbody::fem;

namespace {

struct Point {
  double h_over_R, F_rel, a_rel, F;
};

std::vector<Point> run_hertz(const char* model, double nu = 0.3, std::vector<double> h_over_R = {0.001, 0.002, 0.003,
                                                                                             0.004, 0.005}) {
  Parameters p;
  p.geometry.radius = 50e-6;
  p.geometry.refinement = "coarse";
  p.geometry.pole_refinements = 5;  // contact faces 0.0028 R: 8 across a at h/R = 0.001
  p.geometry.pole_zone_over_R = 0.1;
  p.material.model = model;
  p.material.youngs_modulus_Pa = 1e9;
  p.material.poisson_ratio = nu;
  p.contact.penalty = 100;
  p.loading.h_values_over_R = std::move(h_over_R);
  p.output.verbose = false;
  const auto t0 = std::chrono::steady_clock::now();
  AxisymmetricSolver s(p);
  s.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double R = p.geometry.radius, E = p.material.youngs_modulus_Pa;
  const double Es = E / (2 * (1 - nu * nu)), Rs = R / 2;
  std::printf("  %s: dofs %u, wall %.2f s\n", model, s.n_dofs(), wall);
  std::printf("  h/R       F_N           F_Hertz_N     F/FH-1    a/R       a_Hertz/R  a/aH-1   pen/a\n");
  std::vector<Point> out;
  for (const auto& c : s.curve()) {
    const double FH = 4.0 / 3.0 * Es * std::sqrt(Rs) * std::pow(c.h, 1.5);
    const double aH = std::sqrt(Rs * c.h);
    std::printf("  %.4f  %.6e  %.6e  %+.4f  %.6f  %.6f  %+.4f  %.1e\n", c.h / R, c.F, FH, c.F / FH - 1, c.a / R,
                aH / R, c.a / aH - 1, c.max_penetration / c.a);
    out.push_back({c.h / R, c.F / FH - 1, c.a / aH - 1, c.F});
  }
  return out;
}

// What is asserted and why (issue 3, verification 1):
// - contact radius within 3 % of sqrt(R* h) (issue 3's tolerance);
// - force against an independent reference for the same half granule, not
//   against Hertz itself: Hertz is the half-space limit, and this body (a
//   sphere between two frictionless plates, u_z = -h/2 on the equator, u_r
//   free) differs from the half space by a finite-body term of order a/R
//   (the half space's Boussinesq displacement beyond depth R, ~0.5 F/(E R),
//   Johnson, Contact Mechanics, 1985, sec. 3.2, is cut off; the curved free
//   surface softens the body again, depending on nu). The reference
//   is CalculiX 2.20, CAX8, geometrically LINEAR (the bench/fem_pair deck
//   without NLGEOM), pole elements 0.003 R, run 2026-12-12:
//   F/F_Hertz - 1 = kCcxLinear below at nu = 0.3, +0.006 % at nu = 0 and
//   h/R = 0.005; ccx's mesh sensitivity: pole elements 0.0015 R give +1.15 %
//   (h/R = 0.002, vs +1.31 %) and +2.49 % (0.005, vs +2.56 %).
//   The earlier "greenbody is 1.0 ... 2.6 % too stiff" compared with ccx
//   WITH NLGEOM, whose St. Venant-Kirchhoff law softens in compression by
//   O(strain) ~ O(a/R) and cancelled the finite-body term by accident (ccx
//   NLGEOM: +0.06 % at h/R = 0.005; ccx neo-Hooke NLGEOM: +1.95 %; ccx
//   linear: +2.56 %; greenbody linear +2.55 %, Hencky +2.60 %).
// - the Hencky (production) law against the linear model: the finite-strain
//   effect at a/R <= 0.05 is +0.03 .. +0.05 % (nu = 0.3), bound 0.2 %.
constexpr double kCcxLinear[5] = {0.01071, 0.01313, 0.01910, 0.02115, 0.02560};  // F/F_H - 1, h/R = 0.001 ... 0.005
constexpr double kReferenceBand = 0.003;  // ccx's own mesh sensitivity is ~0.3 % at the smallest h

void check_contact_radius(const std::vector<Point>& pts) {
  ASSERT_EQ(pts.size(), 5u);
  for (const auto& p : pts) EXPECT_LT(std::abs(p.a_rel), 0.03) << "h/R " << p.h_over_R;
}

}  // namespace

TEST(Hertz, ElasticPairAgainstHertz) {
  const auto lin = run_hertz("linear_elastic");  // geometrically linear: the discretisation
  check_contact_radius(lin);
  for (std::size_t i = 0; i < lin.size(); ++i)
    EXPECT_NEAR(lin[i].F_rel, kCcxLinear[i], kReferenceBand) << "h/R " << lin[i].h_over_R;
  const auto hen = run_hertz("elastic");  // Hencky, finite strain: the production law
  check_contact_radius(hen);
  for (std::size_t i = 0; i < hen.size(); ++i) EXPECT_LT(std::abs(hen[i].F / lin[i].F - 1), 0.002);
}

// At nu = 0 the finite-body term of this half granule vanishes (ccx linear:
// +0.006 % at h/R = 0.005), so there Hertz itself is the reference: issue 3's
// 1 % requirement, met with a margin (greenbody linear: -0.002 %).
TEST(Hertz, ForceWithinOnePercentAtNuZero) {
  const auto lin = run_hertz("linear_elastic", 0.0, {0.005});
  ASSERT_EQ(lin.size(), 1u);
  EXPECT_LT(std::abs(lin[0].a_rel), 0.03);
  EXPECT_LT(std::abs(lin[0].F_rel), 0.01);
}
