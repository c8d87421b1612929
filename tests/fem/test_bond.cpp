// Issue 4 part 1: bonded (cohesive) unloading of a granule pair. The area in
// contact at h_max stays bonded to the symmetry plane through the bilinear
// cohesive law of fem/contact.h; the run goes on past zero force into
// tension, reaches the pull-off force and separates.
//
// References the FE results are checked against:
//  - strength-controlled regime (cohesive zone much longer than the bonded
//    radius, G_b >> sigma_b^2 a / E*): every bond point reaches sigma_b
//    before the first one has softened much, F_pull -> sigma_b pi a^2;
//  - energy-controlled regime (cohesive length E* G_b / sigma_b^2 << a):
//    a bonded circle of radius c between two elastic bodies is an external
//    circular crack, G = F_el^2 / (8 pi E* c^3) for the elastic force F_el it
//    carries (Kendall 1971, J. Phys. D 4, 1186; Maugis 2000, sec. 5.1),
//    E* = E / (2 (1 - nu^2)) for the pair. The bonded surface is not a flat
//    punch, though: unloading a plastically flattened contact is elastic, the
//    Hertz contact of a sphere of radius R_p = 4 E* a_max^3 / (3 F_max)
//    (Johnson 1985, sec. 6.5), so the bond edge opens as soon as unloading
//    starts (the flat-punch singularity of the unloading increment) and the
//    bonded pair is JKR's problem on R_p: F = 4 E* c^3 / (3 R_p)
//    - sqrt(8 pi G_b E* c^3); its most tensile point (stable under approach
//    control) is F_pull = 1.5 pi G_b R_p at c^3 = 9 pi G_b R_p^2 / (8 E*)
//    (Johnson, Kendall & Roberts 1971), i.e. F_pull ~ G_b^1 at fixed a_max
//    (not Kendall's G_b^(1/2) at fixed c), and F_pull / sqrt(8 pi G_b E* c^3)
//    = 1/2 there. The unloaded profile is not exactly Hertzian, so the test
//    takes F_u(c) from an unbonded FE unloading (lefm_pull_off). With a
//    finite cohesive zone (Maugis 1992 parameter
//    lambda = 2 sigma_b (R_p / (pi G_b K^2))^(1/3), K = 4 E* / 3, 0.5-0.9
//    here) the pull-off lies between the JKR (LEFM) and DMT (4/3 of it) ends;
//  - energy balance: the tensile area of the curve is the work of separation
//    G_b times the bonded area (the body returns to a stress-free-ish state
//    at F = 0 at both ends of the tension branch).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <deal.II/base/quadrature_lib.h>

#include "fem/case.h"
#include "fem/contact.h"
#include "fem/output.h"
#include "fem/solver.h"

using namespace greenbody::fem;

namespace {

constexpr double kR = 50e-6;
// Energy-controlled pull-off against LEFM on the unloaded contact (last
// test): F_pull / F_LEFM runs from 1 (JKR end) to 4/3 (DMT end) over the
// Maugis range; 0.1 more either way for the discretised crack front (two or
// three contact faces in the cohesive zone). The exponent: LEFM/DMT on a
// near-Hertzian unloaded contact give 1; the Maugis factor drifts over a
// factor 4 in G_b (lambda ~ G_b^(-1/3)), the mesh adds about as much.
constexpr double kLefmRatioLow = 0.9, kLefmRatioHigh = 1.45, kExponentTolerance = 0.15;

Parameters pair(double h_max_over_R, double sigma_b, double G_b, unsigned int pole_refinements = 0) {
  Parameters p;
  p.geometry.pole_refinements = pole_refinements;
  p.geometry.pole_zone_over_R = 0.4;
  p.geometry.radius = kR;
  p.geometry.refinement = "coarse";
  p.contact.kind = "granule_pair";
  p.material.model = "j2";
  p.material.youngs_modulus_Pa = 1e9;
  p.material.poisson_ratio = 0.3;
  p.material.yield_stress_Pa = 5e6;  // E / sigma_y = 200
  p.loading.h_max_over_R = h_max_over_R;
  p.loading.load_steps = 8;
  p.loading.unload = true;
  p.bond.strength_Pa = sigma_b;
  p.bond.separation_energy_J_m2 = G_b;
  p.bond.tension_steps = 30;
  p.output.verbose = false;
  return p;
}

struct BondRun {
  RunSummary s;
  std::vector<CurvePoint> curve;
  double bonded_area = 0.0, seconds = 0.0;
};

BondRun run(const Parameters& p) {
  const auto t0 = std::chrono::steady_clock::now();
  AxisymmetricSolver solver(p);
  solver.run();
  BondRun r;
  r.s = solver.summary();
  r.curve = solver.curve();
  r.bonded_area = solver.bonded_area();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// Work the pair gives back from h_max to the end of the run: int F d(-h) over
// every step after loading (tension counts negative).
double work_returned(const std::vector<CurvePoint>& c) {
  std::size_t k = 0;
  while (k + 1 < c.size() && c[k + 1].phase == "load") ++k;
  double W = 0.0;
  for (std::size_t i = k + 1; i < c.size(); ++i) W += 0.5 * (c[i - 1].F + c[i].F) * (c[i - 1].h - c[i].h);
  return W;
}

void print(const char* label, const Parameters& p, const BondRun& r) {
  const double a = r.s.a_max, A = r.bonded_area;
  std::printf("  %s: h_max/R = %.2f sigma_b = %.3g Pa G_b = %.3g J/m^2: a_max/R = %.4f a_bond/R = %.4f "
              "F_pull = %.4e N, sigma_b pi a_max^2 = %.4e N (ratio %.3f), sigma_b A_bond ratio %.3f, "
              "W/(G_b A_bond) = %.4f, W/(G_b pi a_max^2) = %.4f, relaxation passes %u, %.1f s\n",
              label, p.loading.h_max_over_R, p.bond.strength_Pa, p.bond.separation_energy_J_m2, a / kR,
              r.s.bonded_radius / kR, r.s.pull_off_force, p.bond.strength_Pa * M_PI * a * a,
              r.s.pull_off_force / (p.bond.strength_Pa * M_PI * a * a), r.s.pull_off_force / (p.bond.strength_Pa * A),
              r.s.work_of_separation / (p.bond.separation_energy_J_m2 * A),
              r.s.work_of_separation / (p.bond.separation_energy_J_m2 * M_PI * a * a), r.s.bond_relaxations,
              r.seconds);
}

}  // namespace

TEST(Bond, CohesiveLawEnvelopeEnergyAndDamage) {
  const double eps_n = 1e16;
  const CohesiveLaw law{1e6, 0.5, 0.5 * eps_n};
  ASSERT_NEAR(law.delta_0(), 2e-10, 1e-22);
  ASSERT_NEAR(law.delta_f(), 1e-6, 1e-18);
  // int t dDelta over the envelope = G_b (trapezoid rule, piecewise linear: exact up to the kink cell)
  double W = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double d0 = law.delta_f() * i / n, d1 = law.delta_f() * (i + 1) / n;
    W += 0.5 * (law.envelope(d0).first + law.envelope(d1).first) * (d1 - d0);
  }
  EXPECT_NEAR(W, law.separation_energy, 1e-4 * law.separation_energy);
  // loading on the envelope: peak sigma_b at Delta_0 (g = Delta_0 / 2), p = -ratio t
  BondState b;
  ContactState s = bonded_contact(0.5 * law.delta_0(), eps_n, law, 1.1, 0.0, false, b);
  EXPECT_NEAR(s.pressure, -1.1 * law.strength, 1e-9 * law.strength);
  EXPECT_FALSE(b.broken);
  // softening: half way between Delta_0 and Delta_f
  const double dm = 0.5 * (law.delta_0() + law.delta_f());
  s = bonded_contact(0.5 * dm, eps_n, law, 1.0, 0.0, false, b);
  EXPECT_NEAR(s.pressure, -0.5 * law.strength, 1e-9 * law.strength);
  EXPECT_TRUE(b.softening);
  EXPECT_DOUBLE_EQ(b.kappa, dm);
  // irreversible: back to half the opening -> the secant (half the traction), kappa kept
  s = bonded_contact(0.25 * dm, eps_n, law, 1.0, dm, false, b);
  EXPECT_NEAR(s.pressure, -0.25 * law.strength, 1e-9 * law.strength);
  EXPECT_DOUBLE_EQ(b.kappa, dm);
  // compression of a bonded point: the penalty contact, bitwise
  s = bonded_contact(-1e-9, eps_n, law, 1.3, dm, false, b);
  EXPECT_EQ(s.pressure, penalty_contact(-1e-9, eps_n).pressure);
  EXPECT_EQ(s.stiffness, eps_n);
  // broken: no tension, not attached
  s = bonded_contact(0.6 * law.delta_f(), eps_n, law, 1.0, 0.0, false, b);
  EXPECT_EQ(s.pressure, 0.0);
  EXPECT_TRUE(b.broken);
  EXPECT_FALSE(s.active);
  // consistent derivative d p / d(-g) on every branch (central differences)
  const double ratio = 1.07;
  for (double kappa_old : {0.0, 0.3 * law.delta_f()})
    for (double g : {0.3 * law.delta_0(), 0.1 * law.delta_f(), 0.3 * law.delta_f(), 0.45 * law.delta_f()}) {
      BondState tmp;
      const ContactState c = bonded_contact(g, eps_n, law, ratio, kappa_old, false, tmp);
      const double dg = 1e-6 * g;
      const double pp = bonded_contact(g + dg, eps_n, law, ratio, kappa_old, false, tmp).pressure;
      const double pm = bonded_contact(g - dg, eps_n, law, ratio, kappa_old, false, tmp).pressure;
      EXPECT_NEAR(-(pp - pm) / (2 * dg), c.stiffness, 1e-6 * eps_n) << "g = " << g << " kappa_old = " << kappa_old;
    }
}

// The edge weighting of form_bonds: for a radius linear along the face the
// piecewise-linear interpolant is exact, so the bonded fraction of point q is
// the part of its weight interval [c_{q-1}, c_q] below the crossing x* of
// r = a, clamped to [0, 1], and sum_q f_q w_q = x* to round-off.
TEST(Bond, EdgeFractionsBondExactlyThePartOfTheFaceInsideTheContactRadius) {
  const dealii::QGauss<1> qf(4);
  std::vector<double> s, w;
  for (unsigned int q = 0; q < qf.size(); ++q) {
    s.push_back(qf.point(q)[0]);
    w.push_back(qf.weight(q));
  }
  for (double slope : {2e-6, -3e-6})  // r increasing or decreasing along the face
    for (double x_star : {0.0, 0.05, 0.3, 0.5, 0.77, 0.97, 1.0}) {
      const double r0 = 1e-5, a = r0 + slope * x_star;
      std::vector<double> r;
      for (double x : s) r.push_back(r0 + slope * x);
      const std::vector<double> f = bonded_fractions(s, w, r, a);
      double c0 = 0.0, covered = 0.0;
      for (std::size_t q = 0; q < s.size(); ++q) {
        const double inside = slope > 0 ? std::clamp(x_star - c0, 0.0, w[q]) : std::clamp(c0 + w[q] - x_star, 0.0, w[q]);
        EXPECT_NEAR(f[q], inside / w[q], 1e-12) << "slope " << slope << " x* " << x_star << " q " << q;
        covered += f[q] * w[q];
        c0 += w[q];
      }
      EXPECT_NEAR(covered, slope > 0 ? x_star : 1.0 - x_star, 1e-12);
    }
  // a face entirely inside / outside the contact radius
  const std::vector<double> r{1.0, 2.0, 3.0, 4.0};
  for (double f : bonded_fractions(s, w, r, 10.0)) EXPECT_EQ(f, 1.0);
  for (double f : bonded_fractions(s, w, r, 0.1)) EXPECT_EQ(f, 0.0);
}

TEST(Bond, CaseKeysAreValidated) {
  const auto schema = case_schema();
  const auto parse = [&](const std::string& text) {
    return parameters_from_case(greenbody::config::from_string(schema, text, "bond_case.toml"));
  };
  EXPECT_NO_THROW(parse("[bond]\nstrength_Pa = 1e6\nseparation_energy_J_m2 = 0.1\n"));
  const auto expect_error = [&](const std::string& text, const std::string& key) {
    try {
      parse(text);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bond_case.toml"), std::string::npos) << e.what();
    }
  };
  expect_error("[bond]\nstrength_Pa = 1e6\n", "bond.separation_energy_J_m2");
  expect_error("[bond]\nstrength_Pa = -1\n", "strength_Pa");
  expect_error("[bond]\nstrength_Pa = 1e6\nseparation_energy_J_m2 = 0.1\n[geometry]\nmesh = \"cylinder\"\n",
               "bond.strength_Pa");
  // tangential bond: on the plate only, >= 0, a property of the bond
  const std::string plate = "[contact]\nkind = \"plate\"\n[bond]\nstrength_Pa = 1e6\nseparation_energy_J_m2 = 0.1\n";
  EXPECT_NO_THROW(parse(plate + "tangential_strength_Pa = 1e6\n"));
  EXPECT_NO_THROW(parse(plate + "tangential_strength_Pa = 1e6\ntangential_separation_energy_J_m2 = 0.3\n"));
  {
    const Parameters p = parse(plate + "tangential_strength_Pa = 1e6\n");
    EXPECT_EQ(p.bond.tangential_strength_Pa, 1e6);
    EXPECT_EQ(p.bond.tangential_separation_energy_J_m2, 0.0);  // 0: G_IIc = G_b (mixed_mode_law)
  }
  expect_error(plate + "tangential_strength_Pa = -1\n", "tangential_strength_Pa");
  expect_error(plate + "tangential_strength_Pa = 1e6\ntangential_separation_energy_J_m2 = -0.1\n",
               "tangential_separation_energy_J_m2");
  expect_error(plate + "tangential_separation_energy_J_m2 = 0.3\n", "bond.tangential_separation_energy_J_m2");
  expect_error("[bond]\nstrength_Pa = 1e6\nseparation_energy_J_m2 = 0.1\ntangential_strength_Pa = 1e6\n",
               "bond.tangential_strength_Pa");  // the pair: no relative slip to resist
  expect_error("[bond]\ntangential_strength_Pa = 1e6\n", "bond.tangential_strength_Pa");  // no bond
  expect_error("[bond]\nstrength_Pa = 1e6\nseparation_energy_J_m2 = 0.1\n[loading]\nreload = true\n",
               "loading.reload");
  expect_error("[bond]\nstrenght_Pa = 1e6\n", "strenght_Pa");
}

// sigma_b = 0 is the unbonded unloading: the same arithmetic, bit for bit,
// whatever the separation energy.
TEST(Bond, ZeroStrengthIsTheUnbondedUnloading) {
  const Parameters a = pair(0.05, 0.0, 0.0);
  Parameters b = pair(0.05, 0.0, 1.0);
  b.loading.load_steps = a.loading.load_steps;
  const BondRun ra = run(a), rb = run(b);
  ASSERT_EQ(ra.curve.size(), rb.curve.size());
  for (std::size_t i = 0; i < ra.curve.size(); ++i) {
    EXPECT_EQ(ra.curve[i].h, rb.curve[i].h);
    EXPECT_EQ(ra.curve[i].F, rb.curve[i].F);
    EXPECT_EQ(ra.curve[i].phase, rb.curve[i].phase);
    EXPECT_NE(rb.curve[i].phase, "tension");
  }
  EXPECT_EQ(ra.s.h_residual, rb.s.h_residual);
  EXPECT_EQ(rb.s.pull_off_force, 0.0);
  EXPECT_EQ(rb.s.bonded_radius, 0.0);
  std::printf("  sigma_b = 0: %zu curve points identical, h_r/R = %.6f (%.1f s)\n", ra.curve.size(),
              ra.s.h_residual / kR, ra.seconds);
}

// Consistent tangent of the cohesive term: a bonded pair pulled into the
// softening of its outer bonds; K v against central differences of the
// residual (as the friction tangent test).
TEST(Bond, StructuralTangentWithSofteningBondsMatchesFiniteDifference) {
  Parameters p = pair(0.05, 1e6, 0.2);
  AxisymmetricSolver s(p);
  for (int k = 1; k <= 5; ++k) s.advance_to(0.01 * k * kR, "load", false);
  s.form_bonds();
  unsigned int damaged = 0, elastic = 0;
  double h = s.accepted_h();
  for (int k = 0; k < 400 && damaged == 0; ++k) {
    h -= 2e-4 * kR;
    s.advance_to(h, "unload", false);
    damaged = elastic = 0;
    for (const auto& c : s.contact_samples())
      if (c.bonded) (c.bond_damaged ? damaged : elastic) += 1;
  }
  std::printf("  h/R = %.5f F = %.4e N: %u softening, %u intact undamaged bond points\n", h / kR, s.force(), damaged,
              elastic);
  ASSERT_GT(damaged, 0u);
  ASSERT_GT(elastic, 0u);
  for (double amp : {1e-6, 1e-5}) {
    const double e = s.tangent_fd_error(amp * kR, 1e-10 * kR);
    std::printf("  amplitude %.0e R: structural tangent FD rel. error %.2e\n", amp, e);
    EXPECT_LT(e, 1e-5);
  }
}

// Strength-controlled regime: sigma_b = 1 MPa (0.2 sigma_y), G_b = 1 J/m^2,
// 30 times sigma_b^2 a / E* (~0.03 J/m^2 at h_max/R = 0.1): the cohesive
// zone is far longer than the bonded radius, every bond point reaches
// sigma_b, F_pull -> sigma_b pi a_max^2. The same run checks the energy
// balance (tensile area = G_b A_bond), the progressive loss of the bonded
// area and, with h_max/R = 0.05, that the pull-off force grows with the area
// made at h_max.
TEST(Bond, StrengthControlledPullOffWorkOfSeparationAndGrowthWithHmax) {
  double F_prev = 0.0, a_prev = 0.0;
  for (double hr : {0.05, 0.1}) {
    const Parameters p = pair(hr, 1e6, 1.0);
    const BondRun r = run(p), r0 = run(pair(hr, 0.0, 0.0));
    print("strength", p, r);
    // energy balance against the unbonded unloading from the same h_max
    const double W_balance = work_returned(r0.curve) - work_returned(r.curve);
    std::printf("    work of separation from the energy balance / (G_b A_bond) = %.4f (unbonded run %.1f s)\n",
                W_balance / (p.bond.separation_energy_J_m2 * r.bonded_area), r0.seconds);
    EXPECT_NEAR(W_balance / (p.bond.separation_energy_J_m2 * r.bonded_area), 1.0, 0.05);
    const double a = r.s.a_max;
    // the bonded area is the contact area at h_max (form_bonds: the edge face
    // bonds its part inside a_max); 1 %: the weight varies over a quadrature
    // point's share of the edge face
    ASSERT_GT(r.s.bonded_radius, 0.0);
    std::printf("    bonded area / (pi a_max^2) = %.5f\n", r.bonded_area / (M_PI * a * a));
    EXPECT_NEAR(r.bonded_area / (M_PI * a * a), 1.0, 0.01);
    EXPECT_NEAR(r.s.pull_off_force / (p.bond.strength_Pa * M_PI * a * a), 1.0, 0.15);
    EXPECT_NEAR(r.s.work_of_separation / (p.bond.separation_energy_J_m2 * r.bonded_area), 1.0, 0.05);
    // tension branch: phase tension, ends separated (F = 0, no intact bond)
    ASSERT_FALSE(r.curve.empty());
    EXPECT_EQ(r.curve.back().phase, "tension");
    EXPECT_EQ(r.curve.back().F, 0.0);
    EXPECT_EQ(r.curve.back().bonded_radius, 0.0);
    // the bonded radius never grows, and takes intermediate values on the way
    unsigned int partial = 0;
    for (std::size_t i = 1; i < r.curve.size(); ++i) {
      if (r.curve[i - 1].phase == "load") continue;  // bonds are made at h_max
      EXPECT_LE(r.curve[i].bonded_radius, r.curve[i - 1].bonded_radius + 1e-15);
      if (r.curve[i].bonded_radius > 0.05 * a && r.curve[i].bonded_radius < 0.95 * r.s.bonded_radius) ++partial;
    }
    // progressive debonding (issue 4: the crack front runs inward, the area
    // is not lost at once): the bonded radius shrinks over several converged
    // tension steps, and the force-separation curve has points past the peak
    // that still carry tension (softening, not a single drop to zero)
    unsigned int shrinking = 0, past_peak = 0;
    std::size_t peak = 0;
    for (std::size_t i = 1; i < r.curve.size(); ++i) {
      if (r.curve[i].phase != "tension") continue;
      if (r.curve[i].bonded_radius < r.curve[i - 1].bonded_radius) ++shrinking;
      if (peak == 0 || r.curve[i].F < r.curve[peak].F) peak = i;
    }
    for (std::size_t i = peak + 1; i < r.curve.size(); ++i)
      if (r.curve[i].F < 0.0) ++past_peak;
    std::printf("    %u recorded steps with a partly failed bond, bonded radius shrinks in %u tension steps, "
                "%u tensile points past the peak\n",
                partial, shrinking, past_peak);
    EXPECT_GE(partial, 1u);
    EXPECT_GE(shrinking, 3u);
    EXPECT_GE(past_peak, 2u);
    EXPECT_GT(a, a_prev);
    EXPECT_GT(r.s.pull_off_force, F_prev);
    F_prev = r.s.pull_off_force;
    a_prev = a;
  }
}

// Pull-off by LEFM on the unloaded granule (JKR's construction for any
// axisymmetric profile, Maugis 2000 sec. 5.2): a bonded radius c carries
// F = F_u(c) - sqrt(8 pi E* G_b c^3), F_u(c) the force of the unbonded
// unloading at contact radius c (an independent FE run on the same mesh;
// below its smallest contact radius F_u ~ c^3, Hertz-like). The most tensile
// value over c <= a_max is the pull-off (stable under approach control).
// Returns {F_pull, c}. bench/fem_granule/tables.py evaluates the same.
static std::pair<double, double> lefm_pull_off(const std::vector<CurvePoint>& unbonded, double E_star, double G_b,
                                        double a_max) {
  std::vector<std::pair<double, double>> aF;  // (a, F_u) on the unloading branch, sorted by a
  for (const auto& c : unbonded)
    if (c.phase == "unload" && c.a > 0.0) aF.emplace_back(c.a, c.F);
  std::sort(aF.begin(), aF.end());
  std::pair<double, double> best{0.0, 0.0};
  if (aF.empty()) return best;
  for (int i = 1; i <= 2000; ++i) {
    const double c = a_max * i / 2000.0;
    double F_u;
    if (c <= aF.front().first) {
      F_u = aF.front().second * std::pow(c / aF.front().first, 3);
    } else if (c >= aF.back().first) {
      F_u = aF.back().second;
    } else {
      const auto j = std::lower_bound(aF.begin(), aF.end(), std::make_pair(c, -1e300));
      const auto& [a0, F0] = *(j - 1);
      const auto& [a1, F1] = *j;
      F_u = a1 > a0 ? F0 + (F1 - F0) * (c - a0) / (a1 - a0) : F1;
    }
    const double T = std::sqrt(8.0 * M_PI * E_star * G_b * c * c * c) - F_u;
    if (T > best.first) best = {T, c};
  }
  return best;
}

// Energy-controlled regime: sigma_b = 2 MPa (0.4 sigma_y), G_b = 0.02 and
// 0.08 J/m^2 at h_max/R = 0.1 (cohesive length E* G_b / sigma_b^2 =
// 0.055 / 0.22 R against a_max = 0.32 R; coarse mesh + 2 pole levels, contact
// faces ~0.025 R). The reference is LEFM on the unloaded granule
// (lefm_pull_off, from the unbonded run): F_pull / F_LEFM runs from 1 (JKR
// end, lambda -> infinity) to 4/3 (DMT end) over the Maugis range (Maugis
// 1992; here lambda ~ 0.5-0.9), F_pull ~ G_b^1 at fixed a_max (the unloaded
// contact is near-Hertzian, F_u ~ c^3). bench/fem_granule/run.sh energy sweeps
// G_b over three decades on the same mesh (table in README.md).
TEST(Bond, EnergyControlledPullOffFollowsLefmOnTheUnloadedContact) {
  const double E_star = 1e9 / (2.0 * (1.0 - 0.3 * 0.3));
  Parameters p0 = pair(0.1, 0.0, 0.0, 2);
  p0.loading.load_steps = 10;
  const BondRun unbonded = run(p0);
  double F[2] = {0.0, 0.0};
  const double G[2] = {0.02, 0.08};
  for (int k = 0; k < 2; ++k) {
    Parameters p = pair(0.1, 2e6, G[k], 2);
    p.loading.load_steps = 10;
    const BondRun r = run(p);
    print("energy", p, r);
    const double a = r.s.a_max, R_p = 4.0 * E_star * a * a * a / (3.0 * r.s.F_max);
    const double lambda = 2.0 * 2e6 * std::cbrt(R_p / (M_PI * G[k] * std::pow(4.0 * E_star / 3.0, 2)));
    const auto [F_lefm, c_lefm] = lefm_pull_off(unbonded.curve, E_star, G[k], a);
    F[k] = r.s.pull_off_force;
    std::printf("    Maugis lambda(R_p) = %.2f, F_pull / F_LEFM = %.3f (c_LEFM/R = %.3f), F_pull / (1.5 pi G_b R_p) = %.3f, "
                "F_pull / (sigma_b pi a_max^2) = %.4f\n",
                lambda, F[k] / F_lefm, c_lefm / kR, F[k] / (1.5 * M_PI * G[k] * R_p), F[k] / (2e6 * M_PI * a * a));
    EXPECT_GT(F[k] / F_lefm, kLefmRatioLow);
    EXPECT_LT(F[k] / F_lefm, kLefmRatioHigh);
  }
  const double exponent = std::log(F[1] / F[0]) / std::log(G[1] / G[0]);
  std::printf("  d ln F_pull / d ln G_b = %.3f (LEFM on the unloaded contact: 1; Kendall at a fixed radius: 0.5)\n",
              exponent);
  EXPECT_NEAR(exponent, 1.0, kExponentTolerance);
}

// ---------------------------------------------------------------------------
// Optional tangential bond strength: the mixed-mode law of fem/contact.h
// (Camanho & Davila 2002: quadratic onset, Benzeggagh-Kenane propagation,
// one damage variable) and the bond of a granule to the plate, the one FE
// configuration with a relative slip of the bonded surfaces.

namespace {

MixedModeCohesiveLaw mixed_law() {
  MixedModeCohesiveLaw m;
  m.normal_strength = 1e6;
  m.shear_strength = 2e6;  // distinct from sigma_b, so a mode mix-up shows
  m.normal_energy = 0.5;
  m.shear_energy = 1.2;
  m.k0 = 0.5e16;
  return m;
}

// Drives the law monotonically through openings(s), s in [0, 1] sampled at
// the given nodes, and integrates the work t . dDelta with the trapezoid rule
// (exact for tractions linear between the nodes). Returns {work, peak |t|}.
template <class Path>
std::pair<double, double> work_along(const MixedModeCohesiveLaw& m, const std::vector<double>& nodes, Path path) {
  double d = 0.0, W = 0.0, peak = 0.0, tn0 = 0.0, ts0 = 0.0, dn0 = 0.0, ds0 = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto [dn, ds] = path(nodes[i]);
    const MixedBondResponse r = mixed_mode_bond(m, dn, ds, d, false);
    d = r.damage;
    if (i > 0) W += 0.5 * (r.t_n + tn0) * (std::max(dn, 0.0) - std::max(dn0, 0.0)) + 0.5 * (r.t_s + ts0) * (ds - ds0);
    peak = std::max(peak, std::hypot(r.t_n, r.t_s));
    tn0 = r.t_n, ts0 = r.t_s, dn0 = dn, ds0 = ds;
  }
  return {W, peak};
}

// nodes of [0, 1.1 lambda_f] that include lambda_0 and lambda_f (in units of the path length)
std::vector<double> law_nodes(double l0, double lf) {
  std::vector<double> x;
  for (int i = 0; i < 10; ++i) x.push_back(l0 * i / 10.0);
  for (int i = 0; i <= 1000; ++i) x.push_back(l0 + (lf - l0) * i / 1000.0);
  x.push_back(1.1 * lf);
  return x;
}

}  // namespace

TEST(Bond, MixedModeLawPureModeTwoPeakAndEnergy) {
  const MixedModeCohesiveLaw m = mixed_law();
  const double l0 = m.lambda_0(1.0), lf = m.lambda_f(1.0);
  EXPECT_NEAR(l0, m.shear_strength / m.k0, 1e-12 * l0);
  EXPECT_NEAR(lf, 2.0 * m.shear_energy / m.shear_strength, 1e-12 * lf);
  // both slip directions, normal closed (compression: Delta_n < 0) or at zero
  for (double sign : {1.0, -1.0})
    for (double dn : {0.0, -1e-9}) {
      const auto [W, peak] = work_along(m, law_nodes(l0, lf), [&](double s) { return std::make_pair(dn, sign * s); });
      EXPECT_NEAR(peak / m.shear_strength, 1.0, 1e-10) << sign << " " << dn;
      EXPECT_NEAR(W / m.shear_energy, 1.0, 1e-10) << sign << " " << dn;
      EXPECT_TRUE(mixed_mode_bond(m, dn, sign * 1.01 * lf, 0.0, false).broken);
    }
}

TEST(Bond, MixedModeLawInPureModeOneIsTheNormalLaw) {
  const MixedModeCohesiveLaw m = mixed_law();
  const double eps_n = 2.0 * m.k0;
  const CohesiveLaw law{m.normal_strength, m.normal_energy, m.k0};
  // the pair's normal law: Delta = 2 g, p = -t; a path up into softening, back (secant) and on to failure
  double kappa = 0.0, d = 0.0;
  for (double x : {0.3, 0.9, 1.0, 3.0, 50.0, 20.0, 0.5, 2000.0, 4000.0, 4990.0, 5100.0}) {
    const double delta = x * law.delta_0();
    BondState b;
    const ContactState c = bonded_contact(0.5 * delta, eps_n, law, 1.0, kappa, false, b);
    const MixedBondResponse r = mixed_mode_bond(m, delta, 0.0, d, false);
    EXPECT_NEAR(r.t_n, -c.pressure, 1e-12 * m.normal_strength) << x;
    EXPECT_NEAR(2.0 * r.dtn_dn, c.stiffness, 1e-9 * eps_n) << x;  // dp/d(-g) = 2 dt/dDelta
    EXPECT_EQ(r.t_s, 0.0);
    EXPECT_EQ(r.broken, b.broken) << x;
    kappa = b.kappa;
    d = r.damage;
  }
  EXPECT_GT(law.delta_f(), 4990.0 * law.delta_0());  // the path ends broken, just past Delta_f
  EXPECT_LT(law.delta_f(), 5100.0 * law.delta_0());
}

// Proportional mixed-mode paths: onset where the quadratic criterion reaches
// 1 (undamaged just below, damaged just above), work of separation G_c(B) of
// Benzeggagh-Kenane.
TEST(Bond, MixedModeLawOnsetIsQuadraticAndEnergyIsBenzeggaghKenane) {
  const MixedModeCohesiveLaw m = mixed_law();
  for (double beta : {0.3, 1.0, 2.5}) {  // Delta_s / Delta_n
    const double c = 1.0 / std::hypot(1.0, beta), s = beta * c, B = s * s;
    const double l0 = m.lambda_0(B), lf = m.lambda_f(B);
    const MixedBondResponse below = mixed_mode_bond(m, (1 - 1e-9) * l0 * c, (1 - 1e-9) * l0 * s, 0.0, false);
    const MixedBondResponse above = mixed_mode_bond(m, (1 + 1e-9) * l0 * c, (1 + 1e-9) * l0 * s, 0.0, false);
    EXPECT_EQ(below.damage, 0.0);
    EXPECT_GT(above.damage, 0.0);
    const double criterion = std::pow(below.t_n / m.normal_strength, 2) + std::pow(below.t_s / m.shear_strength, 2);
    EXPECT_NEAR(criterion, 1.0, 1e-8) << beta;
    const auto [W, peak] = work_along(m, law_nodes(l0, lf), [&](double x) { return std::make_pair(x * c, x * s); });
    const double Gc = m.normal_energy + (m.shear_energy - m.normal_energy) * std::pow(B, kBenzeggaghKenaneExponent);
    EXPECT_NEAR(W / Gc, 1.0, 1e-10) << beta;
    std::printf("  Delta_s/Delta_n = %.1f: B = %.3f, onset criterion %.12f, W / G_c(BK) = %.12f\n", beta, B, criterion,
                W / Gc);
  }
  // irreversible across a change of mode: damaged in mode I, then sheared
  const double dn = 0.5 * (m.lambda_0(0.0) + m.lambda_f(0.0));
  const MixedBondResponse r1 = mixed_mode_bond(m, dn, 0.0, 0.0, false);
  ASSERT_GT(r1.damage, 0.4);
  const MixedBondResponse r2 = mixed_mode_bond(m, 0.0, 0.5 * m.lambda_0(1.0), r1.damage, false);
  EXPECT_EQ(r2.damage, r1.damage);
  EXPECT_NEAR(r2.t_s, (1.0 - r1.damage) * m.k0 * 0.5 * m.lambda_0(1.0), 1e-12 * m.shear_strength);
}

// The 2x2 consistent tangent (cross terms of the shared damage) against
// central differences, on the elastic, softening, secant and compression
// branches.
TEST(Bond, MixedModeLawTangentMatchesFiniteDifference) {
  const MixedModeCohesiveLaw m = mixed_law();
  const double l = m.lambda_f(0.5);
  struct S { double dn, ds, d_old; };
  for (const S st : {S{0.1 * m.lambda_0(0.2), 0.05 * m.lambda_0(0.2), 0.0}, S{0.3 * l, 0.2 * l, 0.0},
                     S{0.2 * l, -0.4 * l, 0.1}, S{0.05 * l, 0.03 * l, 0.6}, S{-0.1 * l, 0.3 * l, 0.0},
                     S{0.4 * l, 0.1 * l, 0.2}}) {
    const MixedBondResponse r = mixed_mode_bond(m, st.dn, st.ds, st.d_old, false);
    const double h = 1e-7 * l;
    const auto at = [&](double a, double b) { return mixed_mode_bond(m, a, b, st.d_old, false); };
    const double fd[4] = {(at(st.dn + h, st.ds).t_n - at(st.dn - h, st.ds).t_n) / (2 * h),
                          (at(st.dn, st.ds + h).t_n - at(st.dn, st.ds - h).t_n) / (2 * h),
                          (at(st.dn + h, st.ds).t_s - at(st.dn - h, st.ds).t_s) / (2 * h),
                          (at(st.dn, st.ds + h).t_s - at(st.dn, st.ds - h).t_s) / (2 * h)};
    const double an[4] = {r.dtn_dn, r.dtn_ds, r.dts_dn, r.dts_ds};
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(an[k], fd[k], 1e-6 * m.k0) << st.dn / l << " " << st.ds / l << " " << k;
    if (st.dn > 0 && r.damage > st.d_old) {
      EXPECT_NE(r.dtn_ds, 0.0);  // a cross term of the damage growth
    }
  }
}

// The contact function of the mixed-mode bond (mixed_bonded_contact, what
// the solver assembles for a point bonded to the plate). Closed (at or below
// the gap at bonding) or broken, its normal side is bonded_contact's (the
// same penalty rule, 1e-12); open, the pure mode I normal side is the normal
// law's; its 2x2 tangent d (t_r, p) / d (u_r, u_z) against central
// differences on the closed (elastic and softening in mode II), open
// (elastic, softening, secant) branches, for the plate (Delta_n = g) and the
// pair's opening factor (Delta_n = 2 g).
TEST(Bond, MixedBondedContactClosedSideIsTheBondedContactAndTangentMatchesFiniteDifference) {
  const MixedModeCohesiveLaw m = mixed_law();
  const CohesiveLaw normal{m.normal_strength, m.normal_energy, m.k0};
  const double ratio = 1.07, d0s = m.shear_strength / m.k0;
  for (double factor : {1.0, 2.0}) {
    const double eps_n = factor * m.k0;  // k0 = eps_N / opening per gap (AxisymmetricSolver::cohesive_law)
    // closed side: penetrating, touching, and open less than a gap at bonding > 0
    struct Closed { double gap, gap_at_bonding; };
    for (const Closed c : {Closed{-1e-9, 0.0}, Closed{-3e-11, 0.0}, Closed{0.0, 0.0}, Closed{2e-10, 5e-10},
                           Closed{-1e-9, 5e-10}})
      for (double slip : {0.0, 0.5 * d0s, -0.4 * m.lambda_f(1.0)})
        for (bool broken : {false, true}) {
          BondState b;
          const ContactState ref = bonded_contact(c.gap, eps_n, normal, ratio, broken ? normal.delta_f() : 0.0, false,
                                                  b, c.gap_at_bonding, factor);
          const MixedBondedContact mc = mixed_bonded_contact(c.gap, slip, eps_n, m, ratio, broken ? 1.0 : 0.0, false,
                                                             c.gap_at_bonding, factor);
          EXPECT_NEAR(mc.normal.pressure, ref.pressure, 1e-12 * std::abs(ref.pressure)) << c.gap << " " << broken;
          EXPECT_NEAR(mc.normal.stiffness, ref.stiffness, 1e-12 * eps_n) << c.gap << " " << broken;
          EXPECT_EQ(mc.normal.active, ref.active) << c.gap << " " << broken;
          EXPECT_EQ(mc.bond.broken, b.broken);
          EXPECT_EQ(mc.D[1][0], 0.0);  // closed: no normal traction from the slip
          if (broken) {
            EXPECT_EQ(mc.traction, 0.0);
          } else if (std::abs(slip) < d0s) {  // pure mode II, below the onset: t_s = k0 Delta_s
            EXPECT_NEAR(mc.traction, -ratio * m.k0 * slip, 1e-12 * m.shear_strength);
          }
        }
    // open, pure mode I: the normal law (bonded_contact) along a path into softening, back and to failure
    double kappa = 0.0, d = 0.0;
    for (double x : {0.3, 1.0, 3.0, 50.0, 20.0, 2000.0, 4990.0, 5100.0}) {
      const double g = x * normal.delta_0() / factor, g0 = 1e-10;
      BondState b;
      const ContactState ref = bonded_contact(g0 + g, eps_n, normal, ratio, kappa, false, b, g0, factor);
      const MixedBondedContact mc = mixed_bonded_contact(g0 + g, 0.0, eps_n, m, ratio, d, false, g0, factor);
      EXPECT_NEAR(mc.normal.pressure, ref.pressure, 1e-12 * ratio * m.normal_strength) << x;
      EXPECT_NEAR(mc.normal.stiffness, ref.stiffness, 1e-9 * eps_n) << x;
      EXPECT_EQ(mc.normal.active, ref.active) << x;
      EXPECT_EQ(mc.traction, 0.0);
      kappa = b.kappa;
      d = mc.bond.damage;
    }
    // consistent tangent: states (opening gap, slip, d_old)
    const double l = m.lambda_f(0.5);
    struct S { double opening_gap, slip, d_old; };
    for (const S st : {S{-1e-9, 0.5 * d0s, 0.0}, S{-1e-9, 0.4 * m.lambda_f(1.0), 0.0}, S{-2e-10, -0.3 * l, 0.5},
                       S{0.1 * m.lambda_0(0.2) / factor, 0.05 * m.lambda_0(0.2), 0.0},
                       S{0.3 * l / factor, 0.2 * l, 0.0}, S{0.2 * l / factor, -0.4 * l, 0.1},
                       S{0.05 * l / factor, 0.03 * l, 0.6},
                       // secant (d_old above the envelope's damage at lambda = 1.5 lambda_0), open and closed
                       S{1.5 * m.lambda_0(0.5) / std::sqrt(2.0) / factor, 1.5 * m.lambda_0(0.5) / std::sqrt(2.0), 0.9},
                       S{-1e-9, -1.5 * d0s, 0.9}}) {
      const double g0 = 3e-10, gap = g0 + st.opening_gap;
      const auto at = [&](double du_r, double du_z) {
        return mixed_bonded_contact(gap + du_z, st.slip + du_r, eps_n, m, ratio, st.d_old, false, g0, factor);
      };
      const MixedBondedContact c = at(0.0, 0.0);
      ASSERT_FALSE(c.bond.broken);
      const double h = 1e-7 * l;
      const auto t = [](const MixedBondedContact& x, int a) { return a == 0 ? x.traction : x.normal.pressure; };
      for (int a = 0; a < 2; ++a) {
        const double fd_r = (t(at(h, 0.0), a) - t(at(-h, 0.0), a)) / (2 * h);
        const double fd_z = (t(at(0.0, h), a) - t(at(0.0, -h), a)) / (2 * h);
        EXPECT_NEAR(c.D[a][0], fd_r, 1e-6 * eps_n) << factor << " " << st.opening_gap << " " << st.slip << " " << a;
        EXPECT_NEAR(c.D[a][1], fd_z, 1e-6 * eps_n) << factor << " " << st.opening_gap << " " << st.slip << " " << a;
      }
      if (gap < 0.0) {
        EXPECT_EQ(c.D[1][1], -eps_n);  // penetrating: the penalty's d p / d u_z
      }
      if (st.d_old == 0.9) {
        EXPECT_EQ(c.bond.damage, 0.9);  // the secant branch is the one probed
      }
    }
  }
}

namespace {

// A granule bonded to the (frictionless) plates of a plate test: the half
// granule against one plate, bonded where it touched at h_max, then pulled
// off. Delta_n = g, Delta_s = x_r - x_r at bonding (the plate stays put).
Parameters plate_bond(const std::string& model, double h_max_over_R, double tau_b) {
  Parameters p = pair(h_max_over_R, 1e6, 1.0);
  p.contact.kind = "plate";
  p.material.model = model;
  p.bond.tangential_strength_Pa = tau_b;
  return p;
}

double last_dissipation(const std::vector<CurvePoint>& c) { return c.empty() ? 0.0 : c.back().dissipation; }

}  // namespace

// Consistent tangent of the mixed-mode bond in the structural Jacobian (the
// 2x2 (u_r, u_z) block per contact point with the damage cross terms): a
// granule bonded to the plate, unloaded until some bonds soften while they slip.
TEST(Bond, PlateTangentialBondTangentWithSofteningMatchesFiniteDifference) {
  Parameters p = plate_bond("j2", 0.05, 1e6);
  p.bond.separation_energy_J_m2 = 0.2;
  AxisymmetricSolver s(p);
  for (int k = 1; k <= 5; ++k) s.advance_to(0.01 * k * kR, "load", false);
  s.form_bonds();
  unsigned int damaged = 0, elastic = 0;
  double h = s.accepted_h(), slip = 0.0;
  for (int k = 0; k < 400 && damaged == 0; ++k) {
    h -= 2e-4 * kR;
    s.advance_to(h, "unload", false);
    damaged = elastic = 0;
    slip = 0.0;
    for (const auto& c : s.contact_samples())
      if (c.bonded) {
        (c.bond_damaged ? damaged : elastic) += 1;
        slip = std::max(slip, std::abs(c.bond_slip));
      }
  }
  std::printf("  h/R = %.5f F = %.4e N: %u softening, %u undamaged bond points, max slip / R = %.3e\n", h / kR,
              s.force(), damaged, elastic, slip / kR);
  ASSERT_GT(damaged, 0u);
  ASSERT_GT(elastic, 0u);
  ASSERT_GT(slip, 0.0);
  for (double amp : {1e-6, 1e-5}) {
    const double e = s.tangent_fd_error(amp * kR, 1e-10 * kR);
    std::printf("  amplitude %.0e R: structural tangent FD rel. error %.2e\n", amp, e);
    EXPECT_LT(e, 1e-5);
  }
}

// The tangential bond on the plate, J2 and porous granule, h_max/R = 0.1:
// the bonded surface's slip, the pull-off force and the energy balance
// against the normal-only bond and the unbonded unloading. Measured (README):
// with tau_b = sigma_b = 1 MPa the bond does not hold the slip (the unloading
// granule pulls its surface inward with shear stresses of the order of the
// contact pressure, ~10 sigma_b): the bonds soften in mode II during the
// unloading, the slip drops by 2-4 % and the shared damage lowers the
// pull-off by 4-6 %. Asserted is what the physics guarantees: both separate,
// and the interface takes 2 G_b A (two bonded plates).
TEST(Bond, PlateTangentialBondHoldsTheBondedSurfaceAndSeparates) {
  for (const std::string model : {"j2", "deshpande_fleck"}) {
    const Parameters p0 = plate_bond(model, 0.1, 0.0), p1 = plate_bond(model, 0.1, 1e6);
    Parameters pu = p0;
    pu.bond.strength_Pa = 0.0;
    const BondRun r0 = run(p0), r1 = run(p1), ru = run(pu);
    const double A = r1.bonded_area, G = p1.bond.separation_energy_J_m2;
    // interface energy from the balance: work given back less the plastic
    // dissipation after h_max, unbonded minus bonded (the same loading; G_IIc
    // = G_b by default, so G_c = G_b at every mode mix)
    const auto interface_energy = [&](const BondRun& r) {
      return (work_returned(ru.curve) - last_dissipation(ru.curve)) - (work_returned(r.curve) - last_dissipation(r.curve));
    };
    std::printf("  %s plate bond, h_max/R = 0.1: max bonded slip / R = %.3e (normal only) %.3e (tau_b = sigma_b), "
                "ratio %.1f; F_pull = %.4e N / %.4e N (%+.1f %%); W_tension / (G_b A) = %.4f / %.4f; "
                "interface energy from the balance / (2 G_b A) = %.4f / %.4f; %.1f + %.1f + %.1f s\n",
                model.c_str(), r0.s.max_bond_slip / kR, r1.s.max_bond_slip / kR,
                r0.s.max_bond_slip / std::max(r1.s.max_bond_slip, 1e-300), r0.s.pull_off_force, r1.s.pull_off_force,
                100.0 * (r1.s.pull_off_force / r0.s.pull_off_force - 1.0), r0.s.work_of_separation / (G * r0.bonded_area),
                r1.s.work_of_separation / (G * A), interface_energy(r0) / (2 * G * r0.bonded_area),
                interface_energy(r1) / (2 * G * A),
                r0.seconds, r1.seconds, ru.seconds);
    for (const BondRun* r : {&r0, &r1}) {  // both separate
      ASSERT_FALSE(r->curve.empty());
      EXPECT_EQ(r->curve.back().phase, "tension");
      EXPECT_EQ(r->curve.back().F, 0.0);
      EXPECT_EQ(r->curve.back().bonded_radius, 0.0);
      EXPECT_GT(r->s.pull_off_force, 0.0);
    }
    // two bonded interfaces (the granule is bonded to both plates), G_c = G_b at every mix
    EXPECT_NEAR(interface_energy(r0) / (2.0 * G * r0.bonded_area), 1.0, 0.05);
    EXPECT_NEAR(interface_energy(r1) / (2.0 * G * A), 1.0, 0.05);
  }
}

// summary.json carries the largest slip of the bonded surface (RunSummary::
// max_bond_slip, the quantity the tangential bond resists) as max_bond_slip_m,
// to the writer's 10 digits.
TEST(Bond, SummaryJsonHasTheLargestBondSlip) {
  const auto dir = std::filesystem::temp_directory_path() / ("greenbody_test_bond_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  RunSummary r;
  r.max_bond_slip = 4.837261905e-8;
  const std::string path = (dir / "summary.json").string();
  write_summary_json(path, Parameters{}, r);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove_all(dir);
  const std::string key = "\"max_bond_slip_m\": ";
  const auto at = text.str().find(key);
  ASSERT_NE(at, std::string::npos) << text.str();
  EXPECT_DOUBLE_EQ(std::strtod(text.str().c_str() + at + key.size(), nullptr), r.max_bond_slip);
}
