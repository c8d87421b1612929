// The batch kernels (dem/engine/hertz_mindlin_batch.h, dissipative_batch.h)
// against the scalar law, contact by contact and width by width, and the
// engine's batched rows against its scalar loop, bit for bit.
#include <Eigen/Geometry>  // cross products
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <random>

#include "dem/engine/dissipative_normal.h"
#include "dem/engine/hertz_mindlin_batch.h"
#include "dem/engine/lane_dispatch.h"
#include "test_engine_fixtures.h"

namespace greenbody::dem {
namespace {

using namespace testing;

// Random pair geometry and motion of every kind the engine hands a kernel:
// equal and unequal pairs, a few separated by rounding (r2 just below reach^2
// can give h <= 0), capped and uncapped.
template <std::size_t N>
void random_pairs(batch::PairBatch<N>& b, std::size_t count, bool capped, std::mt19937_64& rng,
                  std::vector<ContactPair>& pairs, bool bonding) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  b.count = count;
  for (std::size_t c = 0; c < count; ++c) {
    const double R_1 = c % 3 == 0 ? 3 * R : R, R_2 = c % 4 == 1 ? 3 * R : R;
    const double m_1 = mass * R_1 * R_1 * R_1 / (R * R * R), m_2 = mass * R_2 * R_2 * R_2 / (R * R * R);
    const double reach = R_1 + R_2;
    const Vec3 direction = Vec3(u(rng), u(rng), u(rng)).normalized();
    double r2 = std::pow(reach * (1 - 0.02 * (0.5 + 0.5 * u(rng))), 2);
    if (c % 16 == 7) r2 = reach * reach * (1 + 1e-15);  // h <= 0 (the engine's r2 < reach^2 and rounding)
    const Vec3 d = std::sqrt(r2) * direction;
    b.dx[c] = d.x(), b.dy[c] = d.y(), b.dz[c] = d.z();
    b.r2[c] = r2;
    b.reach[c] = reach;
    b.radius_1[c] = R_1, b.radius_2[c] = R_2;
    b.effective_radius[c] = R_1 * R_2 / (R_1 + R_2);  // RowPairConstants' arithmetic
    b.effective_mass[c] = m_1 * m_2 / (m_1 + m_2);
    b.rvx[c] = 0.1 * u(rng), b.rvy[c] = 0.1 * u(rng), b.rvz[c] = 0.1 * u(rng);
    b.w1x[c] = 1e3 * u(rng), b.w1y[c] = 1e3 * u(rng), b.w1z[c] = 1e3 * u(rng);
    b.w2x[c] = 1e3 * u(rng), b.w2y[c] = 1e3 * u(rng), b.w2z[c] = 1e3 * u(rng);
    b.cap[c] = capped && c % 3 != 2 ? 1e-4 * (0.1 + std::abs(u(rng))) : std::numeric_limits<double>::infinity();
    pairs.push_back(ContactPair{b.effective_radius[c], b.effective_mass[c], 0.58, bonding});
  }
}

// Hertz–Mindlin contacts: loading and unloading (h_max above h), a spring
// stored or not (k_old 0), sticking and sliding.
struct RandomContacts {
  batch::HertzMindlinBatch batch;
  std::vector<ContactPair> pairs;
  RandomContacts(std::size_t count, bool capped, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    batch::HertzMindlinBatch& b = batch;
    random_pairs(b, count, capped, rng, pairs, false);
    for (std::size_t c = 0; c < count; ++c) {
      const double h = b.reach[c] - std::sqrt(b.r2[c]);
      b.h_max[c] = c % 2 ? h * (1.0 + 0.5 * std::abs(u(rng))) : 0.5 * h;
      // Springs from nothing to well past the Coulomb cap.
      const double spring = c % 5 == 0 ? 0.0 : 1e-3 * std::abs(u(rng));
      b.ftx[c] = spring * u(rng), b.fty[c] = spring * u(rng), b.ftz[c] = spring * u(rng);
      b.k_t[c] = spring > 0 ? 1e3 * (1 + std::abs(u(rng))) : 0.0;
    }
  }
};

// The engine's kinematics of batch slot c, written out here (the oracle).
template <class Batch>
ContactKinematics kinematics_of(const Batch& in, std::size_t c, double dt) {
  const Vec3 d(in.dx[c], in.dy[c], in.dz[c]);
  const double distance = std::sqrt(in.r2[c]);
  const double h = in.reach[c] - distance;
  const Vec3 n = d / distance;
  const Vec3 w_1(in.w1x[c], in.w1y[c], in.w1z[c]), w_2(in.w2x[c], in.w2y[c], in.w2z[c]);
  const Vec3 v_contact = Vec3(in.rvx[c], in.rvy[c], in.rvz[c]) -
                         ((in.radius_1[c] - 0.5 * h) * w_1 + (in.radius_2[c] - 0.5 * h) * w_2).cross(n);
  ContactKinematics kin;
  kin.approach = h;
  kin.normal = n;
  kin.approach_rate = -v_contact.dot(n);
  kin.tangential_velocity = v_contact - v_contact.dot(n) * n;
  kin.tangential_increment = dt * kin.tangential_velocity;
  return kin;
}
// The engine's fracture cap on a response; true if it cut the force.
bool apply_cap(ContactResponse& r, double cap) {
  const double magnitude2 = r.normal_force * r.normal_force + r.tangential_force.squaredNorm();
  if (!(cap < std::numeric_limits<double>::infinity() && magnitude2 > cap * cap)) return false;
  const double scale = cap / std::sqrt(magnitude2);
  r.normal_force *= scale;
  r.tangential_force *= scale;
  return true;
}
// The engine's force on body 1 and torques (arm R - h/2) against the kernel's outputs.
template <class Batch>
bool same_force_and_torques(const Batch& in, const Batch& out, std::size_t c, const ContactKinematics& kin,
                            const ContactResponse& r) {
  const Vec3& n = kin.normal;
  const double h = kin.approach;
  const Vec3 force = r.normal_force * n + r.tangential_force;
  const Vec3 normal_cross_force = n.cross(r.tangential_force);
  const Vec3 torque_1 = (in.radius_1[c] - 0.5 * h) * normal_cross_force;
  const Vec3 torque_2 = (in.radius_2[c] - 0.5 * h) * normal_cross_force;
  return force == Vec3(out.fx[c], out.fy[c], out.fz[c]) && torque_1 == Vec3(out.t1x[c], out.t1y[c], out.t1z[c]) &&
         torque_2 == Vec3(out.t2x[c], out.t2y[c], out.t2z[c]);
}

batch::HertzMindlinConstants constants_of(const ContactLaw& law, double interval, bool capped) {
  return batch::HertzMindlinConstants::of(std::get<HertzNormal>(law.normal()),
                                          {law.damping_coefficient(), 0.58, interval, capped});
}

// Every width the CPU has against the scalar law (ContactLaw::evaluate) with
// the engine's kinematics, torque arms and fracture cap written out here.
TEST(EngineBatch, EveryVectorWidthGivesTheScalarLawsBits) {
  const ContactLaw law = hertz_law(0.5);
  const double dt = 5e-8;
  std::size_t widths_tried = 0;
  for (const bool capped : {false, true}) {
    const RandomContacts input(61, capped, 11);  // 61: the last group of lanes is padded
    for (const std::size_t lanes : {2, 4, 8}) {
      if (!batch::lanes_available(lanes)) continue;
      ++widths_tried;
      batch::HertzMindlinBatch b = input.batch;
      batch::evaluate_on(lanes, constants_of(law, dt, capped), b);
      int differ = 0, separated = 0, sliding = 0, capped_seen = 0;
      for (std::size_t c = 0; c < input.batch.count; ++c) {
        const batch::HertzMindlinBatch& in = input.batch;
        const ContactKinematics kin = kinematics_of(in, c, dt);
        ContactHistory history;
        history.h_max = in.h_max[c];
        history.tangential_force = Vec3(in.ftx[c], in.fty[c], in.ftz[c]);
        history.tangential_stiffness = in.k_t[c];
        ContactResponse r = law.evaluate(input.pairs[c], kin, history);
        separated += r.branch == Branch::separated;
        sliding += r.sliding;
        capped_seen += apply_cap(r, in.cap[c]);
        const bool same = same_force_and_torques(in, b, c, kin, r) && history.h_max == b.h_max[c] &&
                          history.tangential_force == Vec3(b.ftx[c], b.fty[c], b.ftz[c]) &&
                          history.tangential_stiffness == b.k_t[c];
        differ += !same;
        if (!same) ADD_FAILURE() << lanes << " lanes, contact " << c << " differs";
      }
      std::printf("[ batch ] %zu lanes%s: %d of %zu contacts differ (%d separated, %d sliding, %d capped)\n", lanes,
                  capped ? ", capped" : "", differ, input.batch.count, separated, sliding, capped_seen);
      EXPECT_EQ(differ, 0);
      // The random contacts cover each branch.
      EXPECT_GT(separated, 0);
      EXPECT_GT(sliding, 5);
      EXPECT_LT(sliding, 55);
      if (capped) {
        EXPECT_GT(capped_seen, 5);
      }
    }
  }
  EXPECT_GE(widths_tried, 2u);  // 2 lanes always, on each of the two passes
}

// Histories of every branch the dissipative families have, each made by
// driving the law itself, and the approach to evaluate them at (h, the
// pair's own, or one chosen below the residual approach h_r): virgin loading
// (empty or below h), elastic unloading (h_max above h), bonded tension
// (within the peak, past it, opened to failure), a bond damaged earlier and
// closed again, and a pair that may not bond (separated below h_r); springs
// from nothing to well past the cap.
struct DrivenContact {
  ContactHistory history;
  double approach;
};
DrivenContact random_history(const ContactLaw& law, const ContactPair& pair, double h, std::size_t c,
                             std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DrivenContact d{ContactHistory{}, h};
  ContactHistory& history = d.history;
  const auto press = [&](double approach) {
    ContactKinematics k;
    k.approach = approach;
    law.evaluate(pair, k, history);
  };
  const double h_r = [&] {
    if (c % 7 >= 3) press(std::max(h, 1e-3 * R));
    return history.unloading.residual_approach;
  }();
  const BondEnvelope& e = history.bond_envelope;
  switch (c % 7) {
    case 0: break;                              // virgin
    case 1: press(0.7 * h); break;              // loading past an earlier h_max
    case 2: press(h * (1.05 + u(rng))); break;  // unloading
    case 3: d.approach = h_r - u(rng) * e.peak_opening(); break;  // tension within the peak
    case 4:                                                        // past the peak, maybe to failure
      d.approach = h_r - e.peak_opening() - 1.2 * u(rng) * (e.failure_opening - e.peak_opening());
      break;
    case 5: d.approach = h_r - 0.5 * R * 1e-3 * u(rng); break;  // no bond (pair.bonding false): separated
    case 6:                                                      // damaged earlier, closed again
      press(h_r - e.peak_opening() - 0.5 * u(rng) * (e.failure_opening - e.peak_opening()));
      d.approach = h_r - u(rng) * e.peak_opening();
      break;
  }
  if (c % 5 != 0) {
    std::uniform_real_distribution<double> v(-1.0, 1.0);
    const double spring = 5e-3 * u(rng) * u(rng);
    history.tangential_force = spring * Vec3(v(rng), v(rng), v(rng));
    history.tangential_stiffness = 1e3 * (1 + u(rng));
  } else {
    history.tangential_force.setZero();
    history.tangential_stiffness = 0;
  }
  return d;
}

// The dissipative-rule batch (normal_branch_into per contact, then the
// kernel) on every width the CPU has against the scalar law
// (ContactLaw::evaluate) and the engine's kinematics, arms and fracture cap:
// the elastic–plastic adhesive preset and its tabulated law, with damping
// and without.
TEST(EngineBatch, DissipativeKernelGivesTheScalarLawsBitsOnEveryWidth) {
  const ContactLaw damped(ElasticPlasticAdhesiveNormal(example_parameters()), {0.5});
  const ContactLaw undamped(ElasticPlasticAdhesiveNormal(example_parameters()), {1.0});
  const double dt = 5e-8;
  for (const ContactLaw& law : {damped, tabulated_from(damped), undamped}) {
    law.visit([&](const auto& normal) {
      using Normal = std::decay_t<decltype(normal)>;
      if constexpr (Normal::tangential_rule == TangentialRule::dissipative && Normal::can_bond) {
        for (const bool capped : {false, true}) {
          std::mt19937_64 rng(23);
          batch::DissipativeBatch input;
          std::vector<ContactPair> pairs;
          random_pairs(input, 61, capped, rng, pairs, true);
          std::vector<ContactHistory> histories;
          for (std::size_t c = 0; c < input.count; ++c) {
            if (c % 7 == 5) pairs[c].bonding = false;
            const double h = input.reach[c] - std::sqrt(input.r2[c]);
            const DrivenContact d = random_history(law, pairs[c], h, c, rng);
            histories.push_back(d.history);
            if (d.approach != h) {  // the pair moved to the approach chosen
              const double scale = (input.reach[c] - d.approach) / std::sqrt(input.r2[c]);
              input.dx[c] *= scale, input.dy[c] *= scale, input.dz[c] *= scale;
              input.r2[c] = Vec3(input.dx[c], input.dy[c], input.dz[c]).squaredNorm();
            }
          }
          for (const std::size_t lanes : {2, 4, 8}) {
            if (!batch::lanes_available(lanes)) continue;
            batch::DissipativeBatch b = input;
            std::vector<ContactHistory> batched = histories;
            std::vector<char> broke_in_normal(b.count);
            for (std::size_t c = 0; c < b.count; ++c) {
              b.ftx[c] = batched[c].tangential_force.x();
              b.fty[c] = batched[c].tangential_force.y();
              b.ftz[c] = batched[c].tangential_force.z();
              b.k_t[c] = batched[c].tangential_stiffness;
              broke_in_normal[c] = batch::normal_branch_into(normal, pairs[c], b.reach[c] - std::sqrt(b.r2[c]),
                                                             law.damping_coefficient() > 0, batched[c], b, c);
            }
            const batch::DissipativeConstants constants{{law.damping_coefficient(), 0.58, dt, capped},
                                                        8.0 * normal.effective_shear_modulus()};
            batch::evaluate_on(lanes, constants, b);
            int differ = 0, sliding = 0, capped_seen = 0, breaks = 0, shear_breaks = 0, shear_breaks_in_tension = 0;
            int branches[4] = {0, 0, 0, 0};
            for (std::size_t c = 0; c < b.count; ++c) {
              const ContactKinematics kin = kinematics_of(input, c, dt);
              ContactHistory history = histories[c];
              ContactResponse r = law.evaluate(pairs[c], kin, history);
              ++branches[static_cast<int>(r.branch)];
              sliding += r.sliding;
              breaks += r.bond_broke;
              capped_seen += apply_cap(r, input.cap[c]);
              ContactHistory& mine = batched[c];
              mine.tangential_force = Vec3(b.ftx[c], b.fty[c], b.ftz[c]);
              mine.tangential_stiffness = b.k_t[c];
              if (b.bond_broke[c] != 0) {
                mine.bond = BondState::broken;
                ++shear_breaks;
                shear_breaks_in_tension += b.in_tension[c] != 0;
              }
              const bool same = same_force_and_torques(input, b, c, kin, r) && history.h_max == mine.h_max &&
                                history.tangential_force == mine.tangential_force &&
                                history.tangential_stiffness == mine.tangential_stiffness &&
                                history.bond == mine.bond && history.bond_opening_max == mine.bond_opening_max &&
                                history.unloading.residual_approach == mine.unloading.residual_approach &&
                                r.bond_broke == (broke_in_normal[c] || b.bond_broke[c] != 0);
              differ += !same;
              if (!same) ADD_FAILURE() << law.family() << ", " << lanes << " lanes, contact " << c << " differs";
            }
            std::printf("[ batch ] %s%s, %zu lanes%s: %d of %zu differ (branches separated %d, loading %d, "
                        "unloading %d, tension %d; %d sliding, %d bonds broke, %d of them in shear, %d in "
                        "shear while in tension; %d capped)\n",
                        law.family().c_str(), law.damping_coefficient() > 0 ? "" : " undamped", lanes,
                        capped ? ", capped" : "", differ, b.count, branches[0], branches[1], branches[2],
                        branches[3], sliding, breaks, shear_breaks, shear_breaks_in_tension, capped_seen);
            EXPECT_EQ(differ, 0);
            // The random contacts cover each branch.
            for (const int n : branches) EXPECT_GT(n, 2);
            EXPECT_GT(sliding, 3);
            EXPECT_GT(shear_breaks, 0);             // the kernel's combined failure
            EXPECT_GT(breaks, shear_breaks);        // and normal_update's in tension
            EXPECT_GT(shear_breaks_in_tension, 0);  // the contact separates
            if (capped) {
              EXPECT_GT(capped_seen, 3);
            }
          }
        }
      }
    });
  }
}

// The engine's batched rows against its scalar loop on a granular gas
// falling onto a floor (size ratio 3, damping, friction), with granules
// fractured halfway (capped forces, bonds no more), on one and on three
// threads, for Hertz–Mindlin, the elastic–plastic adhesive preset (bonds
// made and broken) and its tabulated law: every position, velocity, force,
// torque and history the same.
class EngineBatchRows : public ::testing::TestWithParam<int> {};

TEST_P(EngineBatchRows, GiveTheScalarLoopsBitsOnAnyTeam) {
  constexpr double kCap = 2e-4;  // [N], about the weight of a granule at the test's gravity
  const ContactLaw preset(ElasticPlasticAdhesiveNormal(example_parameters()), {0.5});
  const ContactLaw law = GetParam() == 0 ? hertz_law(0.5) : GetParam() == 1 ? preset : tabulated_from(preset);
  const int saved = omp_get_max_threads();
  double largest_capped[2] = {0, 0};  // scalar, batched
  const auto run = [&](bool batched, int threads) {
    omp_set_num_threads(threads);
    EngineSettings s = falling_gas_settings();
    s.parallel_threshold = 0;  // use the team even for this small system
    s.batch_contacts = batched;
    Engine e = falling_gas(law, s);
    e.run(1500);
    // The first three granules carrying a contact force above the cap.
    std::vector<std::size_t> fractured;
    for (std::size_t i = 0; i < e.particles().size() && fractured.size() < 3; ++i)
      for (std::size_t j = 0; j < e.particles().size(); ++j)
        if (e.pair_force(i, j).norm() > kCap) {
          fractured.push_back(i);
          break;
        }
    for (const std::size_t i : fractured) e.fracture_particle(i, kCap);
    for (int block = 0; block < 30; ++block) {  // the largest force on a fractured granule meanwhile
      e.run(50);
      for (const std::size_t i : fractured)
        for (std::size_t j = 0; j < e.particles().size(); ++j)
          largest_capped[batched] = std::max(largest_capped[batched], e.pair_force(i, j).norm());
    }
    return e;
  };
  const Engine scalar = run(false, 1), batched = run(true, 1), team = run(true, 3);
  omp_set_num_threads(saved);
  const auto same = [](const Engine& a, const Engine& b) {
    const Particles &p = a.particles(), &q = b.particles();
    bool equal = p.position == q.position && p.velocity == q.velocity && p.angular_velocity == q.angular_velocity &&
                 p.force == q.force && p.torque == q.torque && a.walls()[0].force == b.walls()[0].force &&
                 a.bond_breaks() == b.bond_breaks();
    const ContactLists &la = a.lists(), &lb = b.lists();
    equal = equal && la.pair_entries() == lb.pair_entries();
    for (ContactLists::Index k = 0; equal && k < la.pair_entries(); ++k) {
      const ContactHistory x = la.pair_history(k), y = lb.pair_history(k);
      equal = x.h_max == y.h_max && x.tangential_force == y.tangential_force &&
              x.tangential_stiffness == y.tangential_stiffness && x.bond == y.bond &&
              x.bond_opening_max == y.bond_opening_max && x.unloading.residual_approach == y.unloading.residual_approach;
    }
    return equal;
  };
  EXPECT_TRUE(same(scalar, batched));
  EXPECT_TRUE(same(batched, team));
  EXPECT_GT(scalar.touching_pairs(), 20);
  EXPECT_EQ(scalar.fractured_count(), 3);
  std::printf("[ batch ] %s: %ld touching, %ld bonds broke\n", law.family().c_str(), scalar.touching_pairs(),
              scalar.bond_breaks());
  if (GetParam() > 0) {
    EXPECT_GT(scalar.bond_breaks(), 0);
  }
  // The fractured granules' contacts were held at the cap.
  for (const double largest : largest_capped) {
    EXPECT_GT(largest, 0.5 * kCap);
    EXPECT_LE(largest, kCap * (1 + 1e-12));
  }
}
std::string family_name(const ::testing::TestParamInfo<int>& family) {
  return family.param == 0 ? "HertzMindlin" : family.param == 1 ? "ElasticPlasticAdhesive" : "Tabulated";
}
INSTANTIATE_TEST_SUITE_P(Families, EngineBatchRows, ::testing::Values(0, 1, 2), family_name);

}  // namespace
}  // namespace greenbody::dem
