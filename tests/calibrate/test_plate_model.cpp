// PlateCurve below its first FE load step (calibrate/material/plate_model.cpp):
// zero at h <= 0, then the power law through the first sample with the first
// segment's exponent within [1, 3/2] (Hertz's 3/2 when the FE steps are
// elastic). References: Hertz's plate test in closed form, and the independent
// CalculiX curve the bundled plate tests were drawn from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "calibrate/material/plate_model.h"
#include "common/csv.h"

namespace greenbody::calibrate {
namespace {

// Hertz plate test: each rigid plate flattens the sphere (radius R) by h/2,
// F = (4/3) E' sqrt(R) (h/2)^{3/2}, E' = E/(1 - nu^2) (Johnson 1985, sec. 4.2).
double hertz_plate_force(double h, double R = 50e-6, double E = 1e9, double nu = 0.3) {
  return 4.0 / 3.0 * E / (1 - nu * nu) * std::sqrt(R) * std::pow(h / 2, 1.5);
}

// A loading branch sampled at the load steps h_k = k h_max / steps, k >= 1 (as
// greenbody-fem writes curve.csv: no row at h = 0).
template <class Force>
PlateCurve sampled_from_first_step(Force force, double h_max, int steps) {
  PlateCurve c;
  for (int k = 1; k <= steps; ++k) {
    const double h = h_max * k / steps;
    c.load_h.push_back(h);
    c.load_F.push_back(force(h));
  }
  c.unload_h = {0.9 * h_max, h_max};
  c.unload_F = {0.0, c.load_F.back()};
  return c;
}

TEST(PlateModel, ReproducesHertzBelowTheFirstLoadStep) {
  // Elastic granule (no yield): the FE curve is Hertz's at every step.
  const double h_max = 2e-7;
  const PlateCurve c = sampled_from_first_step([](double h) { return hertz_plate_force(h); }, h_max, 20);
  const double h_1 = c.load_h.front();
  EXPECT_NEAR(c.small_approach_exponent(), 1.5, 1e-12);
  double worst = 0;
  for (int i = 1; i < 100; ++i) {  // (0, h_1), down to 1e-4 h_1
    const double h = h_1 * std::pow(1e-4, 1.0 - i / 100.0);
    worst = std::max(worst, std::abs(c.loading_force(h) / hertz_plate_force(h) - 1));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(c.loading_force(0.0), 0.0);
  EXPECT_EQ(c.loading_force(-1e-9), 0.0);
  // Above h_1 the curve is the samples, linear between them.
  EXPECT_DOUBLE_EQ(c.loading_force(c.load_h[3]), c.load_F[3]);
  EXPECT_DOUBLE_EQ(c.loading_force(0.5 * (c.load_h[3] + c.load_h[4])), 0.5 * (c.load_F[3] + c.load_F[4]));
}

TEST(PlateModel, FollowsTheFirstSegmentExponentWithinFullyPlasticAndHertz) {
  const double h_max = 1.5e-5;
  // An elastic-plastic curve F ~ h^1.25 (between Storakers' fully plastic 1
  // and Hertz's 3/2): reproduced below h_1.
  const PlateCurve ep = sampled_from_first_step([](double h) { return 7e3 * std::pow(h, 1.25); }, h_max, 20);
  EXPECT_NEAR(ep.small_approach_exponent(), 1.25, 1e-12);
  const double h = 0.3 * ep.load_h.front();
  EXPECT_NEAR(ep.loading_force(h) / (7e3 * std::pow(h, 1.25)), 1.0, 1e-12);
  // Outside [1, 3/2] the exponent is held at the nearer bound.
  const PlateCurve steep = sampled_from_first_step([](double x) { return std::pow(x, 2.0); }, h_max, 20);
  const PlateCurve flat = sampled_from_first_step([](double x) { return std::pow(x, 0.5); }, h_max, 20);
  EXPECT_DOUBLE_EQ(steep.small_approach_exponent(), 1.5);
  EXPECT_DOUBLE_EQ(flat.small_approach_exponent(), 1.0);
  // No force at the first step (no contact yet): nothing below it either.
  PlateCurve none = ep;
  none.load_F.front() = 0.0;
  EXPECT_EQ(none.loading_force(0.5 * none.load_h.front()), 0.0);
}

// Continuous and non-decreasing across h_1, for every exponent regime.
TEST(PlateModel, LoadingForceIsContinuousAndMonotoneAtTheFirstStep) {
  const double h_max = 1.5e-5;
  const std::vector<PlateCurve> curves = {
      sampled_from_first_step([](double h) { return hertz_plate_force(h); }, h_max, 20),
      sampled_from_first_step([](double h) { return 7e3 * std::pow(h, 1.25); }, h_max, 20),
      sampled_from_first_step([](double h) { return std::pow(h, 2.0); }, h_max, 20),
      sampled_from_first_step([](double h) { return std::pow(h, 0.5); }, h_max, 7)};
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const PlateCurve& c = curves[k];
    const double h_1 = c.load_h.front(), F_1 = c.load_F.front();
    EXPECT_DOUBLE_EQ(c.loading_force(h_1), F_1) << "curve " << k;
    // |F(h_1 (1 -+ e)) - F_1| <= (slope bound) e F_1: no jump at h_1.
    for (double e : {1e-4, 1e-7, 1e-10}) {
      EXPECT_LE(std::abs(c.loading_force(h_1 * (1 - e)) / F_1 - 1), 2 * e) << "curve " << k << " e " << e;
      EXPECT_LE(std::abs(c.loading_force(h_1 * (1 + e)) / F_1 - 1), 2 * e * h_1 * (c.load_F[1] - F_1) /
                                                                         (F_1 * (c.load_h[1] - h_1)) + 1e-15)
          << "curve " << k << " e " << e;
    }
    double previous = c.loading_force(0.0);
    for (int i = 1; i <= 2000; ++i) {  // [0, 3 h_1]
      const double F = c.loading_force(3 * h_1 * i / 2000.0);
      EXPECT_GE(F, previous) << "curve " << k << " at " << 3 * h_1 * i / 2000.0;
      previous = F;
    }
  }
}

// The independent reference: the CalculiX curve the bundled plate tests were
// sampled from (granule_tests/README.md; steps of 0.375 um). Keeping its every
// other step makes h_1 = 0.75 um, the first step of a 20-step greenbody-fem
// run to 0.15 D; the dropped step at 0.375 um is then predicted from below.
TEST(PlateModel, PredictsTheCalculixForceAtHalfTheFirstStep) {
  const auto t = io::read_csv(std::filesystem::path(GREENBODY_SOURCE_DIR) /
                                  "examples/powder_A/granule_tests/A2_noise_free.csv",
                              {io::ColumnSpec::real("h_m"), io::ColumnSpec::real("F_N"),
                               io::ColumnSpec::real("contact_radius_m"), io::ColumnSpec::text("phase")});
  const auto& h = t.real("h_m");
  const auto& F = t.real("F_N");
  PlateCurve c;
  std::size_t reference = 0;
  for (std::size_t i = 0; i < t.rows() && t.text("phase")[i] == "load"; ++i) {
    if (i == 1) reference = i;
    if (i >= 2 && i % 2 == 0) c.load_h.push_back(h[i]), c.load_F.push_back(F[i]);
  }
  ASSERT_GE(c.load_h.size(), 3u);
  ASSERT_NEAR(h[reference], 0.5 * c.load_h.front(), 1e-12);
  const double error = c.loading_force(h[reference]) / F[reference] - 1;
  const double hertz_error = c.load_F.front() * std::pow(0.5, 1.5) / F[reference] - 1;
  std::printf("F(h_1/2): CalculiX %.5e N; FE-slope law (n = %.4f) %+.3f %%, Hertz 3/2 %+.3f %%, held F_1 %+.1f %%\n",
              F[reference], c.small_approach_exponent(), 100 * error, 100 * hertz_error,
              100 * (c.load_F.front() / F[reference] - 1));
  EXPECT_LT(std::abs(error), 0.02);  // measured -0.6 %; Hertz's 3/2 is -15 %, the held F_1 +139 %
}

}  // namespace
}  // namespace greenbody::calibrate
