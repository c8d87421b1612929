// Issue 3, verification 6 and the load program: load to h/R = 0.5, unload to
// zero force (the release point bracketed, not stepped past), reload; coarse
// mesh (the point is robustness, accuracy is tested elsewhere).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fem/solver.h"

using namespace greenbody::fem;

namespace {
// A J2 granule pair (the default material, E / sigma_y = 200) with linear
// hardening H, loaded to h_max/R in `load_steps` steps.
Parameters j2_pair(double hardening_modulus_Pa, double h_max_over_R, unsigned int load_steps) {
  Parameters p;
  p.material.model = "j2";
  p.material.hardening_modulus_Pa = hardening_modulus_Pa;
  p.loading.h_max_over_R = h_max_over_R;
  p.loading.load_steps = load_steps;
  return p;
}

void check_program(Parameters p) {
  p.geometry.refinement = "coarse";
  p.output.verbose = false;
  p.loading.unload = true;
  p.loading.reload = true;
  AxisymmetricSolver s(p);
  s.run();  // throws SolverError (test failure) if a phase cannot advance
  const double R = p.geometry.radius, h_max = p.loading.h_max_over_R * R;
  const auto& c = s.curve();
  const RunSummary& r = s.summary();
  double F_load = 0, F_reload = 0;
  unsigned int n_unload = 0;
  const CurvePoint* release = nullptr;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c[k].phase == "load" && std::abs(c[k].h - h_max) < 1e-12 * R) F_load = c[k].F;
    if (c[k].phase == "reload" && std::abs(c[k].h - h_max) < 1e-12 * R) F_reload = c[k].F;
    if (c[k].phase == "unload") {
      ++n_unload;
      release = &c[k];
      EXPECT_LE(c[k].F, c[k - 1].F) << "unloading force must decrease, point " << k;
    }
  }
  ASSERT_NE(release, nullptr);
  std::printf("  h_max/R = %.2f: F_max = %.5e N, %u unloading points, released at h_r/R = %.6f (F = %.1e N), "
              "reload F(h_max) = %.5e N (%.2e rel.), %u steps, %u Newton iterations, %u cutbacks, %.1f s\n",
              p.loading.h_max_over_R, F_load, n_unload, release->h / R, release->F, F_reload,
              F_reload / F_load - 1, r.steps, r.newton_iterations, r.cutbacks, r.wall_time_s);
  EXPECT_EQ(release->F, 0.0);
  EXPECT_EQ(release->a, 0.0);
  EXPECT_GT(release->h, 0.5 * h_max);  // plastic: most of the approach is permanent
  EXPECT_LT(release->h, h_max);
  EXPECT_NEAR(r.h_residual, release->h, 0.0);
  EXPECT_GE(n_unload, 10u);  // the unloading branch is sampled, not one jump to zero
  // The last point in contact before the release carries little force: the
  // unloading branch is followed down to the release point.
  EXPECT_LT((release - 1)->F, 0.2 * F_load);
  // Reloading is elastic up to h_max: it returns to the loading force.
  EXPECT_NEAR(F_reload / F_load, 1.0, 5e-3);
}
}  // namespace

TEST(LoadProgram, PerfectlyPlasticPairToHalfTheRadiusUnloadReload) {
  check_program(j2_pair(0.0, 0.5, 20));  // perfectly plastic
}

TEST(LoadProgram, HardeningPairUnloadReload) {
  check_program(j2_pair(50e6, 0.3, 15));
}

TEST(LoadProgram, SmallPlasticContactReleases) {
  // The case of the old failure (Newton stagnating at F ~ 0 near h/R = 0.041
  // after h_max/R = 0.05): the residual scale now includes F_max of the run.
  check_program(j2_pair(0.0, 0.05, 10));
}
