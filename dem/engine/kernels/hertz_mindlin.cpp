// The Hertz–Mindlin kernel (hertz_mindlin_batch.h), compiled once per vector
// width: GB_LANES = 2, 4 or 8, each with its ISA (dem/CMakeLists.txt; lanes.h
// says why per file).
#include "dem/engine/hertz_mindlin_batch.h"
#include "dem/engine/lanes.h"

namespace greenbody::dem::batch {

namespace {

using namespace lanes;

template <std::size_t kWidth>
struct Kernel {
  GB_INLINE static void run(const HertzMindlinConstants& c, HertzMindlinBatch& b) {
    using V = typename Width<kWidth>::V;
    using M = MaskOf<V>;
    using V3 = Vec3Of<V>;
    pad(b, kWidth, {b.h_max, b.ftx, b.fty, b.ftz, b.k_t});
    for (std::size_t g = 0; g < b.count; g += kWidth) {
      const PairKinematics<V, HertzMindlinBatch::capacity> k(b, g, c.interval);
      const V R_star = load<V>(b.effective_radius + g), m_star = load<V>(b.effective_mass + g);
      const V h = k.h;
      const V3 none = zero3<V>();

      // normal_update (Hertz): separated unless h > 0; h_max follows loading
      const M pressed = h > 0.0;
      const V a = sqrt(R_star * h);
      V normal_force = (c.force_factor * a) * h;
      const V normal_stiffness = c.stiffness_factor * a;
      const V h_max = load<V>(b.h_max + g);
      store(b.h_max + g, select(pressed & (h >= h_max), h, h_max));
      // evaluate_with: viscous normal damping on the current stiffness (liggghts rule)
      if (c.damping > 0)
        normal_force = select(normal_stiffness > 0.0,
                              normal_force + (c.damping * sqrt(normal_stiffness * m_star)) * k.approach_rate,
                              normal_force);

      // tangential_update_for<liggghts, false>
      const V k_t = c.shear_factor * a;
      const V k_old = load<V>(b.k_t + g);
      const V3 stored = load3<V>(b.ftx, b.fty, b.ftz, g);
      V3 spring = select(k_old > 0.0, stored * (k_t / k_old), none);
      spring = spring - k_t * k.increment;
      spring = spring - dot(k.n, spring) * k.n;
      V3 damping = none;
      if (c.damping > 0)
        damping = select(k_t > 0.0, ((-c.damping) * sqrt(k_t * m_star)) * k.v_t, damping);
      const V coulomb = c.friction * abs(normal_force);
      V3 total = spring + damping;
      const V stored2 = dot(spring, spring);
      const M sliding = stored2 > coulomb * coulomb;
      spring = select(sliding, spring * (coulomb / sqrt(stored2)), spring);
      total = select(sliding, spring, total);

      // a separated contact: no force, the spring forgotten (h_max kept)
      store3(b.ftx, b.fty, b.ftz, g, select(pressed, spring, none));
      store(b.k_t + g, select(pressed, k_t, V{}));
      store_force_and_torques(c.capped, b, g, k, select(pressed, normal_force, V{}), select(pressed, total, none));
    }
  }
};

}  // namespace

void hertz_mindlin_kernel(Lanes<GB_LANES>, const HertzMindlinConstants& c, HertzMindlinBatch& b) {
  Kernel<GB_LANES>::run(c, b);
}

}  // namespace greenbody::dem::batch
