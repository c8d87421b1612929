// The batched Hertz–Mindlin kernel (dem/engine/hertz_mindlin_batch.h) against
// the scalar law, contact by contact and width by width, and the engine's
// batched rows against its scalar loop, bit for bit.
#include <Eigen/Geometry>  // cross products
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <random>

#include "dem/engine/hertz_mindlin_batch.h"
#include "test_engine_fixtures.h"

namespace greenbody::dem {
namespace {

using namespace testing;

// Random contacts of every kind the engine hands the kernel: equal and
// unequal pairs, loading and unloading (h_max above h), a spring stored or
// not (k_old 0), sticking and sliding, a few separated by rounding (r2 just
// below reach^2 can give h <= 0), capped and uncapped.
struct RandomContacts {
  batch::HertzMindlinBatch batch;
  std::vector<ContactPair> pairs;
  RandomContacts(std::size_t count, bool capped, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    batch::HertzMindlinBatch& b = batch;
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
      const double h = reach - std::sqrt(r2);
      b.h_max[c] = c % 2 ? h * (1.0 + 0.5 * std::abs(u(rng))) : 0.5 * h;
      // Springs from nothing to well past the Coulomb cap.
      const double spring = c % 5 == 0 ? 0.0 : 1e-3 * std::abs(u(rng));
      b.ftx[c] = spring * u(rng), b.fty[c] = spring * u(rng), b.ftz[c] = spring * u(rng);
      b.k_t[c] = spring > 0 ? 1e3 * (1 + std::abs(u(rng))) : 0.0;
      b.cap[c] = capped && c % 3 != 2 ? 1e-4 * (0.1 + std::abs(u(rng))) : std::numeric_limits<double>::infinity();
      pairs.push_back(ContactPair{b.effective_radius[c], b.effective_mass[c], 0.58, false});
    }
  }
};

batch::HertzMindlinConstants constants_of(const ContactLaw& law, double interval, bool capped) {
  const auto& hertz = std::get<HertzNormal>(law.normal());
  batch::HertzMindlinConstants c;
  c.force_factor = 4.0 / 3.0 * hertz.effective_modulus();
  c.stiffness_factor = 2.0 * hertz.effective_modulus();
  c.shear_factor = 8.0 * hertz.effective_shear_modulus();
  c.damping = law.damping_coefficient();
  c.friction = 0.58;
  c.interval = interval;
  c.capped = capped;
  return c;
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
        ContactHistory history;
        history.h_max = in.h_max[c];
        history.tangential_force = Vec3(in.ftx[c], in.fty[c], in.ftz[c]);
        history.tangential_stiffness = in.k_t[c];
        ContactResponse r = law.evaluate(input.pairs[c], kin, history);
        separated += r.branch == Branch::separated;
        sliding += r.sliding;
        const double magnitude2 = r.normal_force * r.normal_force + r.tangential_force.squaredNorm();
        if (in.cap[c] < std::numeric_limits<double>::infinity() && magnitude2 > in.cap[c] * in.cap[c]) {
          const double scale = in.cap[c] / std::sqrt(magnitude2);
          r.normal_force *= scale;
          r.tangential_force *= scale;
          ++capped_seen;
        }
        const Vec3 force = r.normal_force * n + r.tangential_force;
        const Vec3 normal_cross_force = n.cross(r.tangential_force);
        const Vec3 torque_1 = (in.radius_1[c] - 0.5 * h) * normal_cross_force;
        const Vec3 torque_2 = (in.radius_2[c] - 0.5 * h) * normal_cross_force;
        const bool same = force == Vec3(b.fx[c], b.fy[c], b.fz[c]) && torque_1 == Vec3(b.t1x[c], b.t1y[c], b.t1z[c]) &&
                          torque_2 == Vec3(b.t2x[c], b.t2y[c], b.t2z[c]) && history.h_max == b.h_max[c] &&
                          history.tangential_force == Vec3(b.ftx[c], b.fty[c], b.ftz[c]) &&
                          history.tangential_stiffness == b.k_t[c];
        differ += !same;
        if (!same)
          ADD_FAILURE() << lanes << " lanes, contact " << c << ": force " << force.transpose() << " vs " << b.fx[c]
                        << " " << b.fy[c] << " " << b.fz[c];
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

// The engine's batched rows against its scalar loop on a Hertz–Mindlin
// granular gas falling onto a floor (size ratio 3, damping, friction), with
// granules fractured halfway (capped forces), on one and on three threads:
// every position, velocity, force, torque and history the same.
TEST(EngineBatch, BatchedRowsGiveTheScalarLoopsBitsOnAnyTeam) {
  constexpr double kCap = 2e-4;  // [N], about the weight of a granule at the test's gravity
  const int saved = omp_get_max_threads();
  double largest_capped[2] = {0, 0};  // scalar, batched
  const auto run = [&](bool batched, int threads) {
    omp_set_num_threads(threads);
    EngineSettings s = falling_gas_settings();
    s.parallel_threshold = 0;  // use the team even for this small system
    s.batch_contacts = batched;
    Engine e = falling_gas(hertz_law(0.5), s);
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
                 p.force == q.force && p.torque == q.torque && a.walls()[0].force == b.walls()[0].force;
    const ContactLists &la = a.lists(), &lb = b.lists();
    equal = equal && la.pair_entries() == lb.pair_entries();
    for (ContactLists::Index k = 0; equal && k < la.pair_entries(); ++k)
      equal = la.pair_state(k).h_max == lb.pair_state(k).h_max &&
              la.pair_state(k).tangential_force == lb.pair_state(k).tangential_force &&
              la.pair_state(k).tangential_stiffness == lb.pair_state(k).tangential_stiffness;
    return equal;
  };
  EXPECT_TRUE(same(scalar, batched));
  EXPECT_TRUE(same(batched, team));
  EXPECT_GT(scalar.touching_pairs(), 20);
  EXPECT_EQ(scalar.fractured_count(), 3);
  // The fractured granules' contacts were held at the cap.
  for (const double largest : largest_capped) {
    EXPECT_GT(largest, 0.5 * kCap);
    EXPECT_LE(largest, kCap * (1 + 1e-12));
  }
}

}  // namespace
}  // namespace greenbody::dem
