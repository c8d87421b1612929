// Verification of the contact law (issue 2, point 7): closed-form values,
// continuity at every branch switch, no ratchet, dissipation >= 0, a bond
// breaks once, tabulated == preset, Coulomb cap, wall == huge particle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/law/law_tester.h"
#include "law_fixtures.h"

namespace greenbody::dem {
namespace {
using namespace testing;

constexpr double E = 1.0e9, nu = 0.3;
const double E_star = E / (2 * (1 - nu * nu));

double hertz_force(double h, double R_star) { return 4.0 / 3.0 * E_star * std::sqrt(R_star) * std::pow(h, 1.5); }

TEST(Hertz, ClosedFormForceAndContactRadius) {
  const ContactLaw law = hertz_law();
  // Unequal pair: R* = R1 R2/(R1+R2).
  for (const double R2 : {R, 3 * R}) {
    const ContactPair pair = ContactPair::particles(R, R2, mass, mass, 0.5);
    const double R_star = R * R2 / (R + R2);
    for (const double x : {1e-4, 1e-3, 1e-2, 0.1}) {
      ContactHistory history;
      ContactKinematics k;
      k.approach = x * R;
      const auto r = law.evaluate(pair, k, history);
      EXPECT_NEAR(r.normal_force / hertz_force(k.approach, R_star), 1.0, 1e-13);
      EXPECT_NEAR(r.contact_radius / std::sqrt(R_star * k.approach), 1.0, 1e-13);
      EXPECT_NEAR(r.normal_stiffness / (2 * E_star * std::sqrt(R_star * k.approach)), 1.0, 1e-13);
    }
  }
}

TEST(Hertz, UnloadingRetracesLoading) {
  const ContactLaw law = hertz_law();
  Probe p{law, equal_pair()};
  p.at(0.05 * R);
  for (const double x : {0.04, 0.02, 0.001}) {
    const auto r = p.at(x * R);
    EXPECT_EQ(r.branch, Branch::unloading);
    EXPECT_NEAR(r.normal_force / hertz_force(x * R, R / 2), 1.0, 1e-12);
  }
  EXPECT_EQ(p.at(-1e-9).branch, Branch::separated);
}

TEST(Hertz, MindlinTangentialStiffness) {
  const ContactLaw law = hertz_law();
  Probe p{law, equal_pair(0.5)};
  const double h = 0.01 * R;
  p.at(h);
  const double u = 1e-12;
  const auto r = p.at(h, u);
  const double G_star = E / (4 * (1 + nu) * (2 - nu));
  const double k_t = 8 * G_star * std::sqrt(R / 2 * h);
  EXPECT_NEAR(-r.tangential_force.x() / (k_t * u), 1.0, 1e-12);
  EXPECT_FALSE(r.sliding);
}

TEST(ElasticPlasticAdhesive, ReducesToHertzAndToStoraakers) {
  const ContactLaw law = elastic_plastic_law();
  const auto par = example_parameters();
  const double R_star = R / 2;
  const double p_y = par.hardness_factor * par.yield_stress_Pa;
  // Below the point where Hertz's mean pressure reaches p_y, the law is Hertz.
  const double h_p = R_star * std::pow(3 * M_PI * p_y / (4 * E_star), 2);
  Probe small{law, equal_pair()};
  const auto rs = small.at(0.5 * h_p);
  EXPECT_NEAR(rs.normal_force / hertz_force(0.5 * h_p, R_star), 1.0, 1e-13);
  EXPECT_NEAR(rs.contact_radius / std::sqrt(R_star * 0.5 * h_p), 1.0, 1e-13);
  // Fully plastic: F = 3 sigma_y pi a^2, a^2 = 2 c^2 R* h (Storåkers et al.).
  Probe large{law, equal_pair()};
  const double h = 0.3 * R;
  const auto rl = large.at(h);
  const double a2 = 2 * par.plastic_radius_factor * R_star * h;
  EXPECT_NEAR(rl.normal_force / (p_y * M_PI * a2), 1.0, 1e-13);
  EXPECT_NEAR(rl.contact_radius / std::sqrt(a2), 1.0, 1e-13);
}

TEST(ElasticPlasticAdhesive, ThorntonNingUnloading) {
  const ContactLaw law = elastic_plastic_law();
  Probe p{law, equal_pair()};
  const double h_max = 0.2 * R;
  const auto top = p.at(h_max);
  const double h_r = h_max - 3 * top.normal_force / (4 * E_star * top.contact_radius);
  EXPECT_GT(h_r, 0.5 * h_max);  // mostly plastic: most of the approach stays
  EXPECT_NEAR(p.history.unloading.residual_approach / h_r, 1.0, 1e-13);
  // F = (4/3) E* sqrt(R_p) (h - h_r)^{3/2} with R_p = 4 E* a_max^3 / (3 F_max).
  const double R_p = 4 * E_star * std::pow(top.contact_radius, 3) / (3 * top.normal_force);
  for (const double f : {0.9, 0.5, 0.1}) {
    const double h = h_r + f * (h_max - h_r);
    const auto r = p.at(h);
    EXPECT_NEAR(r.normal_force / (4.0 / 3.0 * E_star * std::sqrt(R_p) * std::pow(h - h_r, 1.5)), 1.0, 1e-12);
    EXPECT_NEAR(r.contact_radius / std::sqrt(R_p * (h - h_r)), 1.0, 1e-12);
  }
}

// ---------------------------------------------------------------- all families
struct Family {
  const char* name;
  ContactLaw law;
};
std::vector<Family> families() {
  const ContactLaw epa = elastic_plastic_law();
  return {{"hertz_mindlin", hertz_law()}, {"elastic_plastic_adhesive", epa}, {"tabulated", tabulated_from(epa)}};
}

// |F(h + eps) - F(h - eps)| relative to F's scale must vanish with eps: a jump
// would stay finite. Each switch is probed on a fresh copy of the history.
TEST(AllFamilies, ForceIsContinuousAtEveryBranchSwitch) {
  for (auto& [name, law] : families()) {
    SCOPED_TRACE(name);
    Probe p{law, equal_pair()};
    const double h_max = 0.2 * R;
    p.at(h_max);
    // Mobilise friction first: a shear-dependent normal force must not jump either.
    const double F_max = p.at(h_max, 0.005 * R).normal_force;
    const double eps = 1e-10 * R;
    const double tol = 1e-5 * F_max;
    const auto jump_across = [&](double h_switch) {
      Probe a = p, b = p;
      return std::abs(a.at(h_switch + eps, p.u).normal_force - b.at(h_switch - eps, p.u).normal_force);
    };
    // loading -> unloading at h_max
    EXPECT_LT(jump_across(h_max), tol);
    const double h_r = p.history.unloading.residual_approach;
    // unloading -> tension (or separation) at h_r
    EXPECT_LT(jump_across(h_r), tol) << "at h_r";
    if (p.history.bond == BondState::intact) {
      const auto& env = p.history.bond_envelope;
      EXPECT_LT(jump_across(h_r - env.peak_opening()), tol) << "at the pull-off peak";
    }
    // Along virgin loading (the presets' elastic -> plastic kinks) in fine steps.
    // Steps of 1e-4 in h change F by <= 1.5e-4 F and a by <= 0.75e-4 a on any
    // power-law stretch (exponents <= 3/2); a jump would exceed the bound.
    Probe fresh{law, equal_pair()};
    auto previous = fresh.at(1e-5 * R);
    for (double x = 1e-5; x < 0.3; x *= 1.0 + 1e-4) {
      const auto r = fresh.at(x * R);
      ASSERT_LT(std::abs(r.normal_force - previous.normal_force), 4e-4 * r.normal_force) << "F jumps at h/R = " << x;
      ASSERT_LT(std::abs(r.contact_radius - previous.contact_radius), 4e-4 * r.contact_radius)
          << "a jumps at h/R = " << x;
      previous = r;
    }
  }
}

TEST(AllFamilies, ReloadingReturnsToTheLoadingCurveWithoutRatchet) {
  for (auto& [name, law] : families()) {
    SCOPED_TRACE(name);
    Probe cycled{law, equal_pair()}, monotonic{law, equal_pair()};
    const double h_max = 0.15 * R;
    const double F_top = cycled.at(h_max).normal_force;
    const double h_r = cycled.history.unloading.residual_approach;
    // Just below h_max the contact is on its elastic branch: a law that let
    // h_r or F_max drift from cycle to cycle would show it here.
    const double h_below = h_max * (1 - 1e-9);
    for (int cycle = 0; cycle < 5; ++cycle) {
      cycled.at(0.5 * (h_r + h_max));
      const auto r = cycled.at(h_below);
      EXPECT_EQ(r.branch, Branch::unloading);
      EXPECT_NEAR(r.normal_force / F_top, 1.0, 1e-8);
      EXPECT_EQ(cycled.history.unloading.residual_approach, h_r);
      EXPECT_EQ(cycled.history.h_max, h_max);
    }
    for (const double x : {0.16, 0.2, 0.25}) {
      EXPECT_NEAR(cycled.at(x * R).normal_force / monotonic.at(x * R).normal_force, 1.0, 1e-12);
    }
  }
}

// Sum of |F dh| + |F_T du| along the path: the scale of the quadrature error.
double gross_work(const std::vector<LawTestRecord>& r) {
  double w = 0;
  for (std::size_t i = 1; i < r.size(); ++i)
    w += std::abs(r[i].response.normal_force * (r[i].approach - r[i - 1].approach)) +
         std::abs(r[i].response.tangential_force.x() * (r[i].tangential_displacement - r[i - 1].tangential_displacement));
  return w;
}

TEST(AllFamilies, ClosedCyclesDissipateNonNegativeEnergy) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (auto& [name, law] : families()) {
    SCOPED_TRACE(name);
    const ContactPair pair = equal_pair(0.5);
    // A plastic cycle: load, partial unload, deeper load, back to zero force.
    LoadProgram prog;
    prog.approach = {0, 0.1 * R, 0.05 * R, 0.2 * R, 0.0};
    prog.tangential_displacement = {0, 0, 0, 0, 0};
    const auto plastic = run_law_test(law, pair, prog);
    const double W = work_done(plastic);
    // Trapezoidal quadrature of a closed path: error ~ 1/steps^2 of the gross work.
    EXPECT_GE(W, -1e-5 * gross_work(plastic));
    if (std::string(name) != "hertz_mindlin") {
      EXPECT_GT(W, 0.0);
    }
    // Random closed cycles (the path returns to its start). LIGGGHTS's history
    // rule (Hertz–Mindlin) can gain energy when normal and shear motion
    // combine (LiggghtsHistoryRuleCanGainEnergy): for it, cycles move either
    // the approach or, at a fixed approach, the shear; the others get both.
    const bool combined = std::string(name) != "hertz_mindlin";
    for (int trial = 0; trial < 20; ++trial) {
      const bool shear_only = !combined && trial % 2 == 1;
      const bool with_shear = combined || shear_only;
      const double h_fixed = 0.25 * R * uniform(rng);
      LoadProgram random;
      random.approach.assign(1, shear_only ? h_fixed : 0.0);
      random.tangential_displacement.assign(1, 0.0);
      for (int k = 0; k < 6; ++k) {
        random.approach.push_back(shear_only ? h_fixed : 0.25 * R * uniform(rng));
        random.tangential_displacement.push_back(with_shear ? 0.01 * R * (uniform(rng) - 0.5) : 0.0);
      }
      random.approach.push_back(random.approach.front());
      random.tangential_displacement.push_back(0);
      random.steps_per_segment = 400;
      const auto rec = run_law_test(law, pair, random);
      EXPECT_GE(work_done(rec), -1e-5 * gross_work(rec)) << "trial " << trial;
    }
    // A purely elastic cycle between h_r and h_max returns what it stores.
    Probe top{law, pair};
    top.at(0.1 * R);
    const double h_r = top.history.unloading.residual_approach;
    LoadProgram elastic;
    elastic.approach = {0, 0.1 * R, h_r + 0.3 * (0.1 * R - h_r), 0.1 * R};
    elastic.tangential_displacement = {0, 0, 0, 0};
    elastic.steps_per_segment = 2000;
    auto rec = run_law_test(law, pair, elastic);
    rec.erase(rec.begin(), rec.begin() + elastic.steps_per_segment);  // drop the virgin loading
    const double scale = rec.front().response.normal_force * (0.1 * R - h_r);
    EXPECT_NEAR(work_done(rec) / scale, 0.0, 1e-6);
  }
}

// A broken bond carries no tension on elastic reloading (below h_max); pressed
// past its h_max the contact bonds again over the new, larger area (the binder
// bonds the area made under pressure, Olsson & Larsson 2015 sec. 4), so it
// breaks a second time, at a larger pull-off force.
TEST(BondedFamilies, BondBreaksAndIsMadeAgainOnlyPastItsHmax) {
  for (auto& [name, law] : families()) {
    if (std::string(name) == "hertz_mindlin") continue;
    SCOPED_TRACE(name);
    LoadProgram prog;
    const double h_max = 0.2 * R;
    const double h_r = [&] {
      Probe p{law, equal_pair()};
      p.at(h_max);
      return p.history.unloading.residual_approach;
    }();
    // load, pull past failure, press again (elastic), pull again, press deeper, pull.
    prog.approach = {0, h_max, h_r - 0.05 * R, 0.8 * h_max, h_r - 0.05 * R, 1.2 * h_max, h_r - 0.1 * R};
    prog.tangential_displacement = std::vector<double>(prog.approach.size(), 0.0);
    prog.steps_per_segment = 1000;
    const auto rec = run_law_test(law, equal_pair(), prog);
    int breaks = 0, tension_steps = 0;
    double first_pull_off = 0, second_pull_off = 0;
    bool broken = false, past_h_max = false;
    for (const auto& r : rec) {
      breaks += r.response.bond_broke;
      past_h_max = past_h_max || r.h_max > h_max * (1 + 1e-12);
      if (broken && !past_h_max) {
        ASSERT_GE(r.response.normal_force, 0.0) << "tension on elastic reloading after the break, step " << r.step;
      }
      broken = broken || r.bond == BondState::broken;
      tension_steps += r.response.branch == Branch::tension;
      double& pull_off = past_h_max ? second_pull_off : first_pull_off;
      pull_off = std::max(pull_off, -r.response.normal_force);
    }
    EXPECT_EQ(breaks, 2);
    EXPECT_GT(tension_steps, 20);
    // Pull-off ~ bonded area pi a_max^2: a_max^2 grows ~ h_max on the plastic branch.
    EXPECT_GT(second_pull_off, 1.1 * first_pull_off);
  }
}

TEST(ElasticPlasticAdhesive, PullOffAndWorkOfSeparationFollowTheBondParameters) {
  const auto par = example_parameters();
  const ContactLaw law = elastic_plastic_law(par);
  for (const double x_max : {0.05, 0.1, 0.2, 0.3}) {
    Probe p{law, equal_pair()};
    const auto top = p.at(x_max * R);
    const double area = M_PI * top.contact_radius * top.contact_radius;
    const double h_r = p.history.unloading.residual_approach;
    double pull_off = 0, work = 0, h_prev = h_r, F_prev = 0;
    for (double s = 0; s < 0.05 * R; s += 1e-6 * R) {
      const auto r = p.at(h_r - s);
      pull_off = std::max(pull_off, -r.normal_force);
      work += 0.5 * (F_prev + r.normal_force) * ((h_r - s) - h_prev);  // tension times opening: -F dh >= 0
      F_prev = r.normal_force;
      h_prev = h_r - s;
      if (r.branch == Branch::separated) break;
    }
    EXPECT_NEAR(pull_off / (par.bond_strength_Pa * area), 1.0, 1e-3) << x_max;
    EXPECT_NEAR(work / (par.bond_energy_J_per_m2 * area), 1.0, 1e-3) << x_max;
  }
}

class TabulatedVsPreset : public ::testing::TestWithParam<double> {};

// The kinks of the preset fall anywhere in the grid's segments as sigma_y
// varies; the worst case must stay below 1e-4 at the default resolution.
TEST_P(TabulatedVsPreset, ReproducesThePresetItWasSampledFrom) {
  auto parameters = example_parameters();
  parameters.yield_stress_Pa = GetParam();
  const ContactLaw preset = elastic_plastic_law(parameters);
  const ContactLaw table = tabulated_from(preset);
  double worst = 0;
  // Same size as sampled, and another size (self-similar scaling through R_ref).
  for (const auto& [radius, partner] : {std::pair{R, R}, std::pair{0.37 * R, 0.37 * R}, std::pair{R, 3 * R}}) {
    const ContactPair pair = ContactPair::particles(radius, partner, mass, mass, 0.5);
    for (double x_max = 1e-3; x_max <= 0.5; x_max *= 1.137) {
      Probe a{preset, pair}, b{table, pair};
      const auto compare = [&](double h) {
        const auto ra = a.at(h), rb = b.at(h);
        const double scale = std::max(std::abs(ra.normal_force), 1e-300);
        worst = std::max(worst, std::abs(rb.normal_force - ra.normal_force) / scale);
        if (ra.contact_radius > 0)
          worst = std::max(worst, std::abs(rb.contact_radius - ra.contact_radius) / ra.contact_radius);
        EXPECT_EQ(ra.branch, rb.branch);
      };
      compare(x_max * radius);  // loading
      const double h_r = a.history.unloading.residual_approach;
      for (const double f : {0.9, 0.5, 0.1}) compare(h_r + f * (x_max * radius - h_r));  // unloading
      if (radius == R && partner == R) {
        compare(h_r - 0.5 * a.history.bond_envelope.peak_opening());  // bonded tension
      }
    }
  }
  // The worst case of log-log interpolation: the preset's kinks (elastic ->
  // transitional at h_p, transitional -> fully plastic at h_y) inside a segment.
  const auto& par = parameters;
  const double p_y = par.hardness_factor * par.yield_stress_Pa;
  const double x_p = 0.5 * std::pow(3 * M_PI * p_y / (4 * E_star), 2);
  const double x_y = x_p * std::pow(2 * par.plastic_radius_factor, 2);
  const ContactPair pair = equal_pair();
  for (const double kink : {x_p, x_y}) {
    for (double d = -2e-3; d <= 2e-3; d += 1e-4) {
      Probe a{preset, pair}, b{table, pair};
      const double h = kink * std::exp(d) * R;
      const auto ra = a.at(h), rb = b.at(h);
      worst = std::max({worst, std::abs(rb.normal_force / ra.normal_force - 1),
                        std::abs(rb.contact_radius / ra.contact_radius - 1)});
    }
  }
  EXPECT_LT(worst, 1e-4);
  std::cout << "sigma_y = " << GetParam() << ": worst relative difference tabulated vs preset: " << worst << "\n";
}
INSTANTIATE_TEST_SUITE_P(YieldStresses, TabulatedVsPreset, ::testing::Values(2e6, 5e6, 5.1e6, 6e6, 12e6));

TEST(AllFamilies, TangentialForceNeverExceedsItsCap) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (auto& [name, law] : families()) {
    SCOPED_TRACE(name);
    LoadProgram prog;
    prog.approach.assign(1, 0.0);
    prog.tangential_displacement.assign(1, 0.0);
    for (int k = 0; k < 30; ++k) {
      prog.approach.push_back(0.25 * R * (uniform(rng) - 0.05));
      prog.tangential_displacement.push_back(0.02 * R * (uniform(rng) - 0.5));
    }
    int sliding = 0;
    for (const auto& r : run_law_test(law, equal_pair(0.3), prog)) {
      ASSERT_LE(r.response.tangential_force.norm(), r.response.tangential_cap * (1 + 1e-12) + 1e-300)
          << "step " << r.step;
      if (r.bond != BondState::intact) {
        ASSERT_LE(r.response.tangential_force.norm(), 0.3 * std::max(r.response.normal_force, 0.0) * (1 + 1e-12) + 1e-300);
      }
      sliding += r.response.sliding;
    }
    EXPECT_GT(sliding, 0);  // the program does reach the cap
  }
}

TEST(AllFamilies, WallIsTheLimitOfAVeryLargeSecondParticle) {
  for (auto& [name, law] : families()) {
    SCOPED_TRACE(name);
    const ContactPair wall = ContactPair::wall(R, mass, 0.4, true);
    const ContactPair huge = ContactPair::particles(R, 1e7 * R, mass, 1e21 * mass, 0.4, true);
    LoadProgram prog;
    prog.approach = {0, 0.1 * R, 0.03 * R, 0.2 * R, 0};
    prog.tangential_displacement = {0, 0.002 * R, -0.001 * R, 0.003 * R, 0};
    const auto rw = run_law_test(law, wall, prog);
    const auto rh = run_law_test(law, huge, prog);
    ASSERT_EQ(rw.size(), rh.size());
    double F_scale = 0;
    for (const auto& r : rw) F_scale = std::max(F_scale, std::abs(r.response.normal_force));
    for (std::size_t i = 0; i < rw.size(); ++i) {
      ASSERT_NEAR(rw[i].response.normal_force, rh[i].response.normal_force, 1e-6 * F_scale) << i;
      ASSERT_NEAR(rw[i].response.tangential_force.x(), rh[i].response.tangential_force.x(), 1e-6 * F_scale) << i;
    }
  }
}

}  // namespace
}  // namespace greenbody::dem

namespace greenbody::dem {
namespace {
using namespace testing;

// Two granules colliding head on, integrated with velocity Verlet (relative
// coordinate, reduced mass); returns the coefficient of restitution.
double restitution_of_impact(const ContactLaw& law, double speed) {
  const ContactPair pair = equal_pair(0.0);
  const double m_star = pair.effective_mass;
  const double k_scale = law.max_stiffness(0.01 * R, pair);
  const double dt = 0.002 * std::sqrt(m_star / k_scale) * 2 * M_PI;
  ContactHistory history;
  double h = 0, v = speed;  // v = dh/dt
  double F = 0;
  for (int step = 0; step < 10000000; ++step) {
    v -= 0.5 * dt * F / m_star;
    h += dt * v;
    ContactKinematics k;
    k.approach = h;
    k.approach_rate = v;
    F = h > 0 ? law.evaluate(pair, k, history).normal_force : 0.0;
    v -= 0.5 * dt * F / m_star;
    if (h < 0 && v < 0) return -v / speed;
  }
  return NAN;
}

// The damping coefficient scales with sqrt(k m*) and k ~ h^{1/2} for Hertz, so
// the restitution is the same at every impact speed (Tsuji et al. 1992).
TEST(Damping, HertzRestitutionIsIndependentOfImpactSpeed) {
  const ContactLaw law = hertz_law(0.5);
  const double e_slow = restitution_of_impact(law, 0.01);
  const double e_fast = restitution_of_impact(law, 1.0);
  std::cout << "restitution of LIGGGHTS-style Hertz damping, e = 0.5 set: " << e_slow << " at 0.01 m/s, " << e_fast
            << " at 1 m/s\n";
  EXPECT_NEAR(e_slow, e_fast, 2e-3);
  // LIGGGHTS's sqrt(5/6) factor is the one that makes the set value come out.
  EXPECT_NEAR(e_slow, 0.5, 2e-3);
  EXPECT_NEAR(restitution_of_impact(hertz_law(1.0), 0.1), 1.0, 1e-4);  // undamped: elastic rebound
}

// LIGGGHTS's `model hertz` damping in closed form on a fresh contact (no
// stored spring, no increment): normal c sqrt(2 E* a m*) dh/dt, tangential
// -c sqrt(8 G* a m*) v_t, c = 2 sqrt(5/6) |ln e| / sqrt(ln^2 e + pi^2).
TEST(Damping, HertzMindlinDampingForcesInClosedForm) {
  const double e = 0.5;
  const ContactLaw law = hertz_law(e);
  const ContactPair pair = ContactPair::particles(R, 3 * R, mass, 2 * mass, 0.5);
  const double c = 2 * std::sqrt(5.0 / 6.0) * std::abs(std::log(e)) / std::sqrt(std::log(e) * std::log(e) + M_PI * M_PI);
  const double G_star = E / (4 * (1 + nu) * (2 - nu));
  for (const double x : {1e-4, 1e-2}) {
    ContactHistory history;
    ContactKinematics k;
    k.approach = x * R;
    k.approach_rate = 0.1;
    k.tangential_velocity = Vec3(1e-3, -2e-3, 0);  // slow: sticks (|F_T| << mu F_N)
    const auto r = law.evaluate(pair, k, history);
    const double a = std::sqrt(pair.effective_radius * k.approach);
    const double F_normal = hertz_force(k.approach, pair.effective_radius) +
                            c * std::sqrt(2 * E_star * a * pair.effective_mass) * k.approach_rate;
    const Vec3 F_t = -c * std::sqrt(8 * G_star * a * pair.effective_mass) * k.tangential_velocity;
    EXPECT_FALSE(r.sliding);
    EXPECT_NEAR(r.normal_force / F_normal, 1.0, 1e-13);
    EXPECT_NEAR((r.tangential_force - F_t).norm() / F_t.norm(), 0.0, 1e-13);
  }
}

// Shearing a bonded contact in tension: the bond fails where the combined
// criterion (T/F_b)^2 + (F_T/F_tb)^2 = 1 says (no friction in tension).
TEST(ElasticPlasticAdhesive, BondedShearFailsOnTheCombinedCriterion) {
  const ContactLaw law = elastic_plastic_law();
  for (const double tension_fraction : {0.0, 0.5, 0.9}) {
    Probe p{law, equal_pair(0.5)};
    p.at(0.2 * R);
    const double h_r = p.history.unloading.residual_approach;
    const auto& env = p.history.bond_envelope;
    const double h = h_r - tension_fraction * env.peak_opening();
    const auto start = p.at(h);
    const double T = std::max(-start.normal_force, 0.0);
    const double expected = env.tangential_strength * std::sqrt(1 - std::pow(T / env.pull_off_force, 2)) +
                            0.5 * std::max(start.normal_force, 0.0);
    double F_before = 0;
    bool broke = false;
    for (int k = 1; k < 100000 && !broke; ++k) {
      const auto r = p.at(h, k * 1e-6 * R);
      broke = r.bond_broke;
      if (!broke) F_before = r.tangential_force.norm();
    }
    ASSERT_TRUE(broke);
    EXPECT_NEAR(F_before / expected, 1.0, 2e-3) << "tension fraction " << tension_fraction;
    EXPECT_EQ(p.history.bond, BondState::broken);
  }
}

}  // namespace
}  // namespace greenbody::dem

namespace greenbody::dem {
namespace {
using namespace testing;

// Shear at a light load, press (k_t grows at a fixed shear displacement),
// unshear, release: under LIGGGHTS's rule the contact returns more work than it
// took. This pins down that the Hertz–Mindlin preset is LIGGGHTS's model (the
// peer benchmark), and that the other families' rule does not share the flaw.
TEST(TangentialRules, LiggghtsHistoryRuleCanGainEnergyTheDissipativeRuleCannot) {
  const auto cycle = [](const ContactLaw& law, double h_low, double h_high) {
    LoadProgram p;
    p.approach = {h_low, h_low, h_high, h_high, h_low};
    p.tangential_displacement = {0, 0.002 * R, 0.002 * R, 0, 0};
    p.steps_per_segment = 2000;
    return work_done(run_law_test(law, equal_pair(10.0), p));
  };
  EXPECT_LT(cycle(hertz_law(), 0.01 * R, 0.05 * R), 0.0);
  const ContactLaw epa = elastic_plastic_law();
  // Start the dissipative families on their elastic branch (loaded to 0.1 R before).
  for (const ContactLaw& law : {epa, tabulated_from(epa)}) {
    Probe p{law, equal_pair(10.0)};
    p.at(0.1 * R);
    const double h_r = p.history.unloading.residual_approach;
    LoadProgram prog;
    const double lo = h_r + 0.3 * (0.1 * R - h_r), hi = h_r + 0.9 * (0.1 * R - h_r);
    prog.approach = {0, 0.1 * R, lo, lo, hi, hi, lo};
    prog.tangential_displacement = {0, 0, 0, 0.002 * R, 0.002 * R, 0, 0};
    prog.steps_per_segment = 2000;
    auto rec = run_law_test(law, equal_pair(10.0), prog);
    rec.erase(rec.begin(), rec.begin() + 2 * prog.steps_per_segment);  // from the first visit of `lo` on
    EXPECT_GE(work_done(rec), -1e-6 * gross_work(rec)) << law.family();
  }
}

// Two granules colliding obliquely (normal and tangential relative motion,
// no rotation), velocity Verlet on the relative coordinates; damped, with
// friction. Kinetic energy can only go down, and for Hertz the normal
// restitution is the set one whatever the tangential speed.
struct ImpactOutcome {
  double energy_ratio, normal_restitution;
};
ImpactOutcome oblique_impact(const ContactLaw& law, double v_n, double v_t) {
  const ContactPair pair = ContactPair::particles(R, R, mass, mass, 0.3);
  const double m = pair.effective_mass;
  const double dt = 0.01 * std::sqrt(m / law.max_stiffness(0.02 * R, pair));
  ContactHistory history;
  double h = 0, u = 0, vh = v_n, vu = v_t, Fn = 0, Ft = 0;
  for (int step = 0; step < 20000000; ++step) {
    vh -= 0.5 * dt * Fn / m;
    vu += 0.5 * dt * Ft / m;
    h += dt * vh;
    u += dt * vu;
    ContactKinematics k;
    k.approach = h;
    k.approach_rate = vh;
    k.tangential_increment = Vec3(dt * vu, 0, 0);
    k.tangential_velocity = Vec3(vu, 0, 0);
    const auto r = law.evaluate(pair, k, history);
    Fn = r.normal_force;
    Ft = r.tangential_force.x();
    vh -= 0.5 * dt * Fn / m;
    vu += 0.5 * dt * Ft / m;
    if (history.h_max > 0 && r.branch == Branch::separated && vh < 0 && h < history.unloading.residual_approach - 1e-6 * R)
      return {(vh * vh + vu * vu) / (v_n * v_n + v_t * v_t), -vh / v_n};
  }
  ADD_FAILURE() << "the granules did not separate";
  return {NAN, NAN};
}

// The engine's energy balance takes the spring energy a stiffness change adds
// from detail::SpringRescale::energy_gain; it must be what the law's rescale
// of the stored spring actually adds, 0.5 |F|^2 / k_t after minus before (no
// increment, no slip, the spring in the contact plane), for a softer and a
// stiffer contact under both rules; the dissipative rule never adds any.
TEST(TangentialRules, SpringRescaleEnergyIsWhatTheLawsRescaleAdds) {
  // Without a bond (a bonded contact's shear stiffness stays that of the bonded area).
  const ContactPair unbonded = ContactPair::particles(R, R, mass, mass, 10.0, false);
  const auto check = [&](const ContactLaw& law, double h_spring, double h_new, bool dissipative) {
    Probe p{law, unbonded};
    p.at(0.1 * R);  // the dissipative families: onto their elastic branch
    p.at(h_spring);
    p.at(h_spring, 0.001 * R);
    const Vec3 F_old = p.history.tangential_force;
    const double k_old = p.history.tangential_stiffness;
    EXPECT_GT(F_old.norm(), 0.0);
    EXPECT_FALSE(p.at(h_new, 0.001 * R).sliding);
    const double k_t = p.history.tangential_stiffness;
    const double e_old = 0.5 * F_old.squaredNorm() / k_old;
    const double measured = 0.5 * p.history.tangential_force.squaredNorm() / k_t - e_old;
    const double predicted =
        dissipative ? detail::SpringRescale<TangentialRule::dissipative>::energy_gain(F_old.squaredNorm(), k_old, k_t)
                    : detail::SpringRescale<TangentialRule::liggghts>::energy_gain(F_old.squaredNorm(), k_old, k_t);
    EXPECT_NEAR(predicted, measured, 1e-12 * e_old) << law.family() << " h " << h_spring / R << " -> " << h_new / R;
    EXPECT_GT(std::abs(measured), 0.05 * e_old);  // the stiffness did change
    if (dissipative) EXPECT_LE(predicted, 0.0);
    return predicted;
  };
  EXPECT_GT(check(hertz_law(), 0.02 * R, 0.05 * R, false), 0.0);  // LIGGGHTS: a stiffer contact gains
  EXPECT_LT(check(hertz_law(), 0.05 * R, 0.02 * R, false), 0.0);
  const ContactLaw epa = elastic_plastic_law();
  Probe probe{epa, unbonded};
  probe.at(0.1 * R);
  const double h_r = probe.history.unloading.residual_approach;
  const double lo = h_r + 0.3 * (0.1 * R - h_r), hi = h_r + 0.9 * (0.1 * R - h_r);
  for (const ContactLaw& law : {epa, tabulated_from(epa)}) {
    check(law, lo, hi, true);
    check(law, hi, lo, true);
  }
}

TEST(Damping, ObliqueImpactNeverGainsEnergyAndKeepsTheNormalRestitution) {
  ContactLaw hertz = hertz_law(0.5);
  ElasticPlasticAdhesiveParameters no_bond = example_parameters();
  no_bond.bond_strength_Pa = 0;  // a bond would hold the granules together
  const ContactLaw epa(ElasticPlasticAdhesiveNormal(no_bond), {0.5});
  for (const ContactLaw& law : {hertz, epa, tabulated_from(epa)}) {
    for (const double v_t : {0.0, 0.1, 1.0}) {
      const auto out = oblique_impact(law, 0.1, v_t);
      EXPECT_LE(out.energy_ratio, 1.0 + 1e-6) << law.family() << " v_t = " << v_t;
      if (law.family() == "hertz_mindlin") {
        EXPECT_NEAR(out.normal_restitution, 0.5, 3e-3) << "v_t = " << v_t;
      }
    }
  }
}

TEST(TangentialRules, StoredForceFollowsARotatingContactPlane) {
  const ContactLaw epa = elastic_plastic_law();
  for (const ContactLaw& law : {hertz_law(), epa}) {
    const ContactPair pair = equal_pair(10.0);
    ContactHistory history;
    ContactKinematics k;
    k.approach = 0.05 * R;
    law.evaluate(pair, k, history);
    k.tangential_increment = Vec3(1e-3 * R, 0, 0);
    const double before = law.evaluate(pair, k, history).tangential_force.norm();
    // Turn the contact by 30 degrees about y with no new displacement.
    const double angle = M_PI / 6;
    k.normal = Vec3(std::sin(angle), 0, std::cos(angle));
    k.tangential_increment.setZero();
    const auto r = law.evaluate(pair, k, history);
    EXPECT_NEAR(r.tangential_force.dot(k.normal), 0.0, 1e-12 * before) << law.family();
    const double expected = law.family() == "hertz_mindlin" ? before * std::cos(angle) : before;  // LIGGGHTS projects
    EXPECT_NEAR(r.tangential_force.norm() / expected, 1.0, 1e-12) << law.family();
  }
}

TEST(ElasticPlasticAdhesive, DamagedBondUnloadsAndReloadsOnTheSecant) {
  const ContactLaw law = elastic_plastic_law();
  Probe p{law, equal_pair()};
  p.at(0.2 * R);
  const double h_r = p.history.unloading.residual_approach;
  const BondEnvelope env = p.history.bond_envelope;
  const double s_damage = 0.5 * (env.peak_opening() + env.failure_opening);
  const double T_damage = -p.at(h_r - s_damage).normal_force;
  EXPECT_NEAR(T_damage / env.envelope(s_damage), 1.0, 1e-12);
  const double fraction = T_damage / env.pull_off_force;
  EXPECT_NEAR(p.history.bond_strength_fraction(), fraction, 1e-12);
  for (const double f : {0.5, 0.2, 0.9}) {  // back and forth below the largest opening
    EXPECT_NEAR(-p.at(h_r - f * s_damage).normal_force / (f * T_damage), 1.0, 1e-12);
  }
  // Reloading past h_max makes a new bond over the larger area: healed.
  p.at(0.21 * R);
  EXPECT_EQ(p.history.bond_strength_fraction(), 1.0);
  // Returning exactly to h_max does not.
  Probe q{law, equal_pair()};
  q.at(0.2 * R);
  q.at(h_r - s_damage);
  q.at(0.2 * R);
  EXPECT_NEAR(q.history.bond_strength_fraction(), fraction, 1e-12);
}

TEST(AllFamilies, ZeroFrictionCarriesNoShearUnlessBonded) {
  for (auto& [name, law] : families()) {
    Probe p{law, ContactPair::particles(R, R, mass, mass, 0.0, /*bonding=*/false)};
    p.at(0.1 * R);
    const auto r = p.at(0.1 * R, 0.01 * R);
    EXPECT_EQ(r.tangential_force.norm(), 0.0) << name;
    EXPECT_TRUE(r.sliding) << name;
  }
}

}  // namespace
}  // namespace greenbody::dem
