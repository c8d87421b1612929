// Issue 3, verification 2 (+ Newton convergence of verification 3): a
// cylinder compressed between frictionless plates to 50 % height reduction,
// J2 with linear hardening, against the analytical finite-strain solution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cylinder_fixture.h"
#include "fem/solver.h"

using namespace greenbody::fem;
using greenbody::fem::fixtures::cylinder_compression;
using greenbody::fem::fixtures::largest_radius_error;

namespace {

// Uniaxial compression, logarithmic strains, plastic incompressibility:
//   eps_z = ln(lambda_z) = tau_z / E - eps_p   (tau_z < 0, Kirchhoff)
//   eps_r = -nu tau_z / E + eps_p / 2,  |tau_z| = sigma0 + H eps_p
// => eps_p = (|ln lambda_z| - sigma0/E) / (1 + H/E) (once yielded),
//    radius = R0 exp(eps_r)  (-> R0 / sqrt(lambda_z) for rigid-plastic),
//    F = |tau_z| / J * pi r^2 = |tau_z| pi R0^2 / lambda_z.
struct Analytical {
  double F, radius;
};
Analytical analytical(double lz, double E, double nu, double s0, double H, double R0) {
  const double ez = std::abs(std::log(lz));
  const double ep = std::max(0.0, (ez - s0 / E) / (1.0 + H / E));
  const double tau = ep > 0 ? s0 + H * ep : E * ez;
  const double er = nu * tau / E + 0.5 * ep;
  return {tau * M_PI * R0 * R0 / lz, R0 * std::exp(er)};
}

}  // namespace

TEST(Cylinder, HomogeneousCompressionLinearHardening) {
  Parameters p = cylinder_compression("j2", 1e9, 0.3, 5e6, 50e6);
  p.output.verbose = true;
  // tangent predictor: with the (exact here) extrapolation predictor Newton
  // needs only 2 corrections and hits round-off before an order can be seen
  p.extrapolate = false;
  AxisymmetricSolver s(p);
  s.run();
  const double R0 = p.geometry.radius, H0 = p.geometry.cylinder_height;
  // The deformation is homogeneous, hence exactly representable by Q2: the
  // only errors are the Newton tolerance and round-off. The issue asks for
  // 0.5 %; we check 1e-6, which a wrong kinematic or constitutive term fails.
  double worst_F = 0;
  for (const auto& c : s.curve()) {
    const double lz = 1.0 - c.h / H0;
    const Analytical an = analytical(lz, 1e9, 0.3, 5e6, 50e6, R0);
    worst_F = std::max(worst_F, std::abs(c.F / an.F - 1));
    std::printf("  lambda_z %.3f  F %.8e N  analytical %.8e N  rel %.2e\n", lz, c.F, an.F, c.F / an.F - 1);
  }
  const double lz = 1.0 - s.accepted_h() / H0;
  ASSERT_NEAR(lz, 0.5, 1e-12);
  const Analytical an = analytical(lz, 1e9, 0.3, 5e6, 50e6, R0);
  const double worst_r = largest_radius_error(s, H0, an.radius);
  std::printf("  final radius %.8e m, analytical %.8e m (R0/sqrt(lambda) = %.8e m)\n",
              s.deformed_radius_at(0.5 * H0), an.radius, R0 / std::sqrt(lz));
  std::printf("  max rel. error: force %.2e, radius %.2e\n", worst_F, worst_r);
  EXPECT_LT(worst_F, 1e-6);
  EXPECT_LT(worst_r, 1e-6);

  // Quadratic convergence of Newton in the last step (log above): the
  // order p = ln(r_{k+1}/r_k) / ln(r_k/r_{k-1}) over pairs above round-off.
  const auto& r = s.last_residual_history();
  double best = 0;
  for (std::size_t k = 1; k + 1 < r.size(); ++k)
    if (r[k + 1] > 1e-14 && r[k] < 1e-2) best = std::max(best, std::log(r[k + 1] / r[k]) / std::log(r[k] / r[k - 1]));
  std::printf("  Newton residuals of the last step:");
  for (double v : r) std::printf(" %.2e", v);
  std::printf("\n  observed convergence order %.2f\n", best);
  EXPECT_GT(best, 1.7);  // quadratic = 2; 1.7 allows for the pre-asymptotic pair
}
