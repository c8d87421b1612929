// Consistency of the assembled structural tangent (material + F-bar + hoop +
// contact) with a central finite difference of the residual.
#include <gtest/gtest.h>

#include <cstdio>

#include "fem/solver.h"

using namespace greenbody::fem;

TEST(Tangent, StructuralTangentMatchesFiniteDifference) {
  for (const std::string model : {"elastic", "j2"}) {
    for (bool fbar : {false, true}) {
      Parameters p;
      p.geometry.refinement = "coarse";
      p.material.model = model;
      p.fbar = fbar;
      p.output.verbose = false;
      p.material.yield_stress_Pa = 1e6;  // the random perturbation below yields many points
      AxisymmetricSolver s(p);
      const double R = p.geometry.radius;
      // random perturbation 1e-2 R of the reference state (contact, plastic and
      // elastic points); FD step 1e-9 R:
      // truncation ~ (1e-9)^2 relative, round-off ~ 1e-16 / 1e-9 = 1e-7.
      const double e = s.tangent_fd_error(1e-2 * R, 1e-9 * R);
      std::printf("  %-8s fbar=%d  structural tangent FD rel. error %.2e\n", model.c_str(), fbar, e);
      EXPECT_LT(e, 1e-5);
    }
  }
}

TEST(Tangent, AtConvergedContactState) {
  // Hencky elastic pair converged at h/R = 0.01 (31 contact points active).
  Parameters p;
  p.geometry.refinement = "coarse";
  p.geometry.pole_refinements = 2;
  p.material.model = "elastic";
  p.output.verbose = false;
  p.loading.h_values_over_R = {0.01};
  AxisymmetricSolver s(p);
  s.run();
  const double R = p.geometry.radius;
  for (double amp : {0.0, 1e-5, 1e-3}) {
    const double e = s.tangent_fd_error(amp * R, 1e-10 * R);
    std::printf("  amplitude %.0e R: structural tangent FD rel. error %.2e\n", amp, e);
    EXPECT_LT(e, 1e-5);  // FD step 1e-10 R: truncation negligible, round-off ~1e-7
  }
}
