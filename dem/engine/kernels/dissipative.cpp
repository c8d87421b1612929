// The dissipative-rule kernel (dissipative_batch.h), compiled once per vector
// width: GB_LANES = 2, 4 or 8, each with its ISA (dem/CMakeLists.txt; lanes.h
// says why per file).
#include "dem/engine/dissipative_batch.h"
#include "dem/engine/lanes.h"

namespace greenbody::dem::batch {

namespace {

using namespace lanes;

template <std::size_t kWidth>
struct Kernel {
  GB_INLINE static void run(const DissipativeConstants& c, DissipativeBatch& b) {
    using V = typename Width<kWidth>::V;
    using M = MaskOf<V>;
    using V3 = Vec3Of<V>;
    const V one = V{} + 1.0;
    pad(b, kWidth, {b.normal_force, b.damping_stiffness, b.shear_radius, b.separated, b.in_tension, b.bonded,
                  b.strength_fraction, b.pull_off_force, b.tangential_strength, b.tension, b.ftx, b.fty, b.ftz, b.k_t});
    for (std::size_t g = 0; g < b.count; g += kWidth) {
      const PairKinematics<V, DissipativeBatch::capacity> k(b, g, c.interval);
      const V m_star = load<V>(b.effective_mass + g);
      const V3 none = zero3<V>();
      const M separated = load<V>(b.separated + g) != 0.0;

      // evaluate_with: viscous normal damping (its stiffness chosen per branch by the engine)
      V normal_force = load<V>(b.normal_force + g);
      if (c.damping > 0) {
        const V k_n = load<V>(b.damping_stiffness + g);
        normal_force =
            select(k_n > 0.0, normal_force + (c.damping * sqrt(k_n * m_star)) * k.approach_rate, normal_force);
      }

      // tangential_update_for<dissipative, true>
      const V k_t = c.shear_factor * load<V>(b.shear_radius + g);
      const V k_old = load<V>(b.k_t + g);
      V3 spring = load3<V>(b.ftx, b.fty, b.ftz, g);
      // rotated with the contact plane, keeping its magnitude
      const V magnitude2 = dot(spring, spring);
      const V magnitude = sqrt(magnitude2);
      V3 rotated = spring - dot(k.n, spring) * k.n;
      const V projected = sqrt(dot(rotated, rotated));
      rotated = select(projected > 0.0, rotated * (magnitude / projected), none);
      spring = select(magnitude2 > 0.0, rotated, spring);
      // a softer contact carries less, a stiffer one adds nothing: min(1, k_t/k_old)
      spring = select(k_old > 0.0, spring * min(one, k_t / k_old), none);
      spring = spring - k_t * k.increment;
      V3 damping = none;
      if (c.damping > 0) damping = select(k_t > 0.0, ((-c.damping) * sqrt(k_t * m_star)) * k.v_t, damping);

      const V coulomb = c.friction * max(normal_force, V{});
      V tangential_cap = coulomb;
      const M bonded = load<V>(b.bonded + g) != 0.0;
      const V f = load<V>(b.strength_fraction + g);
      const V ratio = min(load<V>(b.tension + g) / (f * load<V>(b.pull_off_force + g)), one);
      const V bonded_cap = (f * load<V>(b.tangential_strength + g)) * sqrt(1.0 - ratio * ratio);
      tangential_cap = select(bonded & (f > 0.0), tangential_cap + bonded_cap, tangential_cap);
      // combined normal/shear failure of the bond; in tension the contact then separates
      const M broke = bonded & (sqrt(dot(spring, spring)) > tangential_cap);
      tangential_cap = select(broke, coulomb, tangential_cap);
      V3 total = spring + damping;
      const V total2 = dot(total, total);
      const M sliding = total2 > tangential_cap * tangential_cap;
      total = select(sliding, total * (tangential_cap / sqrt(total2)), total);
      const V stored2 = dot(spring, spring);
      spring = select(sliding & (stored2 > tangential_cap * tangential_cap),
                      spring * (tangential_cap / sqrt(stored2)), spring);

      // separated, or the bond broke in tension: no force, the spring forgotten
      const M gone = separated | (broke & (load<V>(b.in_tension + g) != 0.0));
      store3(b.ftx, b.fty, b.ftz, g, select(gone, none, spring));
      store(b.k_t + g, select(gone, V{}, k_t));
      store(b.bond_broke + g, select(broke, one, V{}));
      store_force_and_torques(c.capped, b, g, k, select(gone, V{}, normal_force), select(gone, none, total));
    }
  }
};

}  // namespace

void dissipative_kernel(Lanes<GB_LANES>, const DissipativeConstants& c, DissipativeBatch& b) {
  Kernel<GB_LANES>::run(c, b);
}

}  // namespace greenbody::dem::batch
