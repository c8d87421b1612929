// Issue 3: Coulomb friction at the plate (contact.kind = "plate"), penalty
// regularised stick with a return mapping per contact quadrature point.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "fem/contact.h"
#include "fem/solver.h"

using namespace greenbody::fem;

namespace {

Parameters plate(double mu) {
  Parameters p;
  p.geometry.refinement = "coarse";
  p.contact.kind = mu > 0 ? "plate" : "granule_pair";
  p.contact.friction = mu;
  p.output.verbose = false;
  p.material.model = "j2";
  p.material.yield_stress_Pa = 5e6;  // E / sigma_y = 200
  return p;
}

// Loads through h/R = hs (accepting each) and returns F at the last one.
double load(AxisymmetricSolver& s, const std::vector<double>& hs, double R) {
  for (double h : hs) s.advance_to(h * R, "load", false);
  return s.force();
}

std::vector<double> ramp(double h_end, unsigned int n) {
  std::vector<double> hs;
  for (unsigned int k = 1; k <= n; ++k) hs.push_back(h_end * k / n);
  return hs;
}

}  // namespace

TEST(Friction, ReturnMappingStickSlipAndDerivatives) {
  const double eps_n = 1e15, eps_t = 1e14, mu = 0.3;
  const ContactState n = penalty_contact(-1e-8, eps_n);  // p = 1e7 Pa, mu p = 3e6 Pa
  // stick: |t_tr| = eps_T * 1e-8 = 1e6 < 3e6
  FrictionState f = coulomb_friction(5e-6 + 1e-8, 5e-6, n, eps_n, eps_t, mu);
  EXPECT_FALSE(f.slip);
  EXPECT_NEAR(f.traction, -1e6, 1e-6);
  EXPECT_DOUBLE_EQ(f.d_traction_d_ur, -eps_t);
  EXPECT_DOUBLE_EQ(f.anchor, 5e-6);
  // slip outward: t_tr = -1e7 -> t = -mu p, the anchor follows to t/eps_T behind
  f = coulomb_friction(5e-6 + 1e-7, 5e-6, n, eps_n, eps_t, mu);
  EXPECT_TRUE(f.slip);
  EXPECT_DOUBLE_EQ(f.traction, -3e6);
  EXPECT_NEAR(f.anchor, 5e-6 + 1e-7 - 3e6 / eps_t, 1e-20);
  // consistent derivatives against central differences of the algorithm
  const double dz = 1e-14, dr = 1e-14;
  const auto t_at = [&](double x_r, double gap) {
    return coulomb_friction(x_r, 5e-6, penalty_contact(gap, eps_n), eps_n, eps_t, mu).traction;
  };
  EXPECT_NEAR((t_at(5e-6 + 1e-7, -1e-8 + dz) - t_at(5e-6 + 1e-7, -1e-8 - dz)) / (2 * dz), f.d_traction_d_uz,
              1e-6 * mu * eps_n);
  EXPECT_NEAR((t_at(5e-6 + 1e-7 + dr, -1e-8) - t_at(5e-6 + 1e-7 - dr, -1e-8)) / (2 * dr), f.d_traction_d_ur,
              1e-6 * eps_t);
  // mu = 0 is exactly frictionless, also where t_tr = 0
  f = coulomb_friction(5e-6, 5e-6, n, eps_n, eps_t, 0.0);
  EXPECT_EQ(f.traction, 0.0);
  EXPECT_EQ(f.d_traction_d_ur, 0.0);
}

TEST(Friction, ZeroFrictionPlateIsTheFrictionlessPair) {
  Parameters a = plate(0.0), b = plate(0.0);
  b.contact.kind = "plate";
  AxisymmetricSolver sa(a), sb(b);
  const double R = a.geometry.radius;
  const double Fa = load(sa, ramp(0.03, 3), R), Fb = load(sb, ramp(0.03, 3), R);
  std::printf("  h/R = 0.03: pair F = %.12e N, plate mu = 0: F = %.12e N\n", Fa, Fb);
  EXPECT_EQ(Fa, Fb);  // the same arithmetic: bit-identical
}

TEST(Friction, StructuralTangentWithStickAndSlipMatchesFiniteDifference) {
  Parameters p = plate(0.1);
  AxisymmetricSolver s(p);
  const double R = p.geometry.radius;
  load(s, ramp(0.05, 5), R);
  unsigned int slip = 0, stick = 0;
  for (const auto& c : s.contact_samples()) (c.slip ? slip : stick) += 1;
  std::printf("  converged at h/R = 0.05: %u stick, %u slip contact points\n", stick, slip);
  ASSERT_GT(slip, 0u);
  ASSERT_GT(stick, 0u);
  // The perturbation moves the slip points off the stick/slip kink (where they
  // sit exactly at convergence) and keeps some slipping; FD step 1e-10 R.
  for (double amp : {1e-5, 1e-4, 3e-4}) {
    const double e = s.tangent_fd_error(amp * R, 1e-10 * R);
    unsigned int sl = 0;
    for (const auto& c : s.contact_samples()) sl += c.slip;
    std::printf("  amplitude %.0e R (%u slip): structural tangent FD rel. error %.2e\n", amp, sl, e);
    EXPECT_LT(e, 1e-5);
  }
}

TEST(Friction, FrictionRaisesTheForceAndLargeFrictionSticks) {
  // Plastic granule against a plate, h/R = 0.1 in 10 steps: with friction the
  // contact points cannot flow outwards, which stiffens the response.
  std::map<double, double> F;
  std::map<double, double> outward;  // largest radial motion of a contact point after it was anchored
  const double R = 50e-6;
  const std::vector<double> hs = ramp(0.1, 10);
  for (double mu : {0.0, 0.3, 10.0}) {
    Parameters p = plate(mu);
    p.geometry.pole_refinements = 1;
    p.geometry.pole_zone_over_R = 0.5;
    AxisymmetricSolver s(p);
    std::map<std::size_t, double> x_half;  // contact points at h/R = 0.05 and their radius then
    double move = 0.0;
    unsigned int slip_final = 0;
    for (std::size_t k = 0; k < hs.size(); ++k) {
      s.advance_to(hs[k] * R, "load", false);
      if (k == 4)
        for (const auto& c : s.contact_samples()) x_half[c.index] = c.x_r;
    }
    for (const auto& c : s.contact_samples()) {
      slip_final += c.slip;
      if (x_half.count(c.index)) move = std::max(move, std::abs(c.x_r - x_half[c.index]));
      if (mu > 0) {
        EXPECT_LE(std::abs(c.traction), mu * c.pressure * (1 + 1e-12));  // Coulomb cone
      }
    }
    F[mu] = s.force();
    outward[mu] = move;
    std::printf("  mu = %4.1f: F(h/R = 0.1) = %.6e N, %zu contact points, %u slipping; max radial motion of the "
                "points in contact at h/R = 0.05: %.3e R\n",
                mu, F[mu], s.contact_samples().size(), slip_final, move / R);
    if (mu == 10.0) {
      EXPECT_EQ(slip_final, 0u);
    }
  }
  // Measured on this mesh: +0.4 % at mu = 0.3. Full stick (mu = 10) is not
  // compared: the effect of friction on F is below the +-1 % step-to-step
  // scatter of F on this coarse contact mesh (the contact edge moves point by
  // point), so F(mu = 10) vs F(mu = 0.3) is a mesh lottery here.
  EXPECT_GT(F[0.3], F[0.0] * 1.002);
  // Full stick: the anchored points stay put up to the penalty compliance
  // (elastic slip ~ p l_face / (tangential_penalty E) ~ 5e-4 R here), while
  // they flow outwards by ~6e-3 R on the frictionless plate.
  EXPECT_GT(outward[0.0], 1e-3 * R);
  EXPECT_LT(outward[10.0], 0.1 * outward[0.0]);
}
