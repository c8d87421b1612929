// The batch kernel (hertz_mindlin_batch.h), compiled once per vector width.
//
// This file is compiled with -fno-math-errno (sqrt on vectors becomes sqrtpd,
// not a call per lane; the results are the same) and -ffp-contract=off (no
// fused multiply-add where AVX-512 offers one: the scalar law's roundings on
// every width).
#include "dem/engine/hertz_mindlin_batch.h"

#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

// Vectors wider than the baseline registers: GCC warns that they would be
// passed in memory between functions; everything here is inlined.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace greenbody::dem::batch {

void HertzMindlinBatch::pad(std::size_t lanes) {
  double* const fields[] = {dx,  dy,  dz,  r2,  reach, radius_1, radius_2, effective_radius, effective_mass,
                            rvx, rvy, rvz, w1x, w1y,   w1z,      w2x,      w2y,              w2z,
                            cap, h_max, ftx, fty, ftz, k_t};
  for (std::size_t c = count; c % lanes != 0; ++c)
    for (double* f : fields) f[c] = f[count - 1];
}

namespace {

// GCC vector types of W doubles and their masks; every helper is forced
// inline so that it takes the ISA of the kernel it is inlined into.
template <std::size_t W>
struct Width {
  typedef double V __attribute__((vector_size(W * sizeof(double))));
};
#define GB_INLINE [[gnu::always_inline]] inline

template <class V>
using MaskOf = decltype(V{} < V{});
template <class V>
constexpr std::size_t lanes_of = sizeof(V) / sizeof(double);

template <class V>
GB_INLINE V load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V>
GB_INLINE void store(double* p, const V& v) {
  std::memcpy(p, &v, sizeof v);
}
// Lane by lane, correctly rounded like std::sqrt (GCC makes one sqrtpd of it).
template <class V>
GB_INLINE V sqrt(const V& x) {
  V r;
  for (std::size_t l = 0; l < lanes_of<V>; ++l) r[l] = __builtin_sqrt(x[l]);
  return r;
}
template <class V>
GB_INLINE V abs(const V& x) {
  V r;
  for (std::size_t l = 0; l < lanes_of<V>; ++l) r[l] = __builtin_fabs(x[l]);
  return r;
}
template <class V>
GB_INLINE V select(const MaskOf<V>& m, const V& a, const V& b) {
  return m ? a : b;
}

template <class V>
struct Vec3Of {
  V x, y, z;
};
template <class V>
GB_INLINE Vec3Of<V> operator+(const Vec3Of<V>& a, const Vec3Of<V>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class V>
GB_INLINE Vec3Of<V> operator-(const Vec3Of<V>& a, const Vec3Of<V>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class V, class S>
GB_INLINE Vec3Of<V> operator*(const S& s, const Vec3Of<V>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class V>
GB_INLINE Vec3Of<V> operator*(const Vec3Of<V>& a, const V& s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class V>
GB_INLINE Vec3Of<V> operator/(const Vec3Of<V>& a, const V& s) {
  return {a.x / s, a.y / s, a.z / s};
}
// Eigen's order for a 3-vector: (x0 y0 + x1 y1) + x2 y2.
template <class V>
GB_INLINE V dot(const Vec3Of<V>& a, const Vec3Of<V>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
template <class V>
GB_INLINE Vec3Of<V> cross(const Vec3Of<V>& a, const Vec3Of<V>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class V>
GB_INLINE Vec3Of<V> select(const MaskOf<V>& m, const Vec3Of<V>& a, const Vec3Of<V>& b) {
  return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}

template <std::size_t kWidth>
GB_INLINE void evaluate_lanes(const HertzMindlinConstants& c, HertzMindlinBatch& b) {
  using V = typename Width<kWidth>::V;
  using M = MaskOf<V>;
  using V3 = Vec3Of<V>;
  constexpr double inf = std::numeric_limits<double>::infinity();
  b.pad(kWidth);
  for (std::size_t g = 0; g < b.count; g += kWidth) {
    const V3 d{load<V>(b.dx + g), load<V>(b.dy + g), load<V>(b.dz + g)};
    const V reach = load<V>(b.reach + g), R_1 = load<V>(b.radius_1 + g), R_2 = load<V>(b.radius_2 + g);
    const V R_star = load<V>(b.effective_radius + g), m_star = load<V>(b.effective_mass + g);
    // engine.cpp: h, n, kinematics
    const V distance = sqrt(load<V>(b.r2 + g));
    const V h = reach - distance;
    const V3 n = d / distance;
    const V arm_1 = R_1 - 0.5 * h, arm_2 = R_2 - 0.5 * h;
    const V3 w_1{load<V>(b.w1x + g), load<V>(b.w1y + g), load<V>(b.w1z + g)};
    const V3 w_2{load<V>(b.w2x + g), load<V>(b.w2y + g), load<V>(b.w2z + g)};
    const V3 relative_velocity{load<V>(b.rvx + g), load<V>(b.rvy + g), load<V>(b.rvz + g)};
    const V3 v_contact = relative_velocity - cross(arm_1 * w_1 + arm_2 * w_2, n);
    const V v_normal = dot(v_contact, n);
    const V approach_rate = -v_normal;
    const V3 v_t = v_contact - v_normal * n;
    const V3 increment = c.interval * v_t;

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
                            normal_force + (c.damping * sqrt(normal_stiffness * m_star)) * approach_rate, normal_force);

    // tangential_update_for<liggghts, false>
    const V k_t = c.shear_factor * a;
    const V k_old = load<V>(b.k_t + g);
    const V3 stored{load<V>(b.ftx + g), load<V>(b.fty + g), load<V>(b.ftz + g)};
    const V zero{};
    V3 spring = select(k_old > 0.0, stored * (k_t / k_old), V3{zero, zero, zero});
    spring = spring - k_t * increment;
    spring = spring - dot(n, spring) * n;
    V3 damping{zero, zero, zero};
    if (c.damping > 0)
      damping = select(k_t > 0.0, ((-c.damping) * sqrt(k_t * m_star)) * v_t, damping);
    const V coulomb = c.friction * abs(normal_force);
    V3 total = spring + damping;
    const V stored2 = dot(spring, spring);
    const M sliding = stored2 > coulomb * coulomb;
    spring = select(sliding, spring * (coulomb / sqrt(stored2)), spring);
    total = select(sliding, spring, total);

    // a separated contact: no force, the spring forgotten (h_max kept)
    const V3 none{zero, zero, zero};
    spring = select(pressed, spring, none);
    store(b.ftx + g, spring.x);
    store(b.fty + g, spring.y);
    store(b.ftz + g, spring.z);
    store(b.k_t + g, select(pressed, k_t, zero));
    normal_force = select(pressed, normal_force, zero);
    total = select(pressed, total, none);

    // engine.cpp cap_force: a fractured granule's force scaled onto its cap
    if (c.capped) {
      const V cap = load<V>(b.cap + g);
      const V magnitude2 = normal_force * normal_force + dot(total, total);
      const M over = (cap < inf) & (magnitude2 > cap * cap);
      const V scale = cap / sqrt(magnitude2);
      normal_force = select(over, normal_force * scale, normal_force);
      total = select(over, total * scale, total);
    }

    // the force on body 1 and the torques (arm R - h/2 on each body)
    const V3 force = normal_force * n + total;
    const V3 normal_cross_force = cross(n, total);
    const V half_approach = 0.5 * h;
    const V3 torque_1 = (R_1 - half_approach) * normal_cross_force;
    const V3 torque_2 = (R_2 - half_approach) * normal_cross_force;
    store(b.fx + g, force.x);
    store(b.fy + g, force.y);
    store(b.fz + g, force.z);
    store(b.t1x + g, torque_1.x);
    store(b.t1y + g, torque_1.y);
    store(b.t1z + g, torque_1.z);
    store(b.t2x + g, torque_2.x);
    store(b.t2y + g, torque_2.y);
    store(b.t2z + g, torque_2.z);
  }
}

void evaluate_sse2(const HertzMindlinConstants& c, HertzMindlinBatch& b) { evaluate_lanes<2>(c, b); }
__attribute__((target("avx2"))) void evaluate_avx2(const HertzMindlinConstants& c, HertzMindlinBatch& b) {
  evaluate_lanes<4>(c, b);
}
__attribute__((target("avx512f"))) void evaluate_avx512(const HertzMindlinConstants& c, HertzMindlinBatch& b) {
  evaluate_lanes<8>(c, b);
}

}  // namespace

bool lanes_available(std::size_t lanes) {
  if (lanes == 2) return true;
  if (lanes == 4) return __builtin_cpu_supports("avx2");
  if (lanes == 8) return __builtin_cpu_supports("avx512f");
  return false;
}

void evaluate_on(std::size_t lanes, const HertzMindlinConstants& c, HertzMindlinBatch& b) {
  if (!lanes_available(lanes))
    throw std::invalid_argument("hertz_mindlin_batch: no " + std::to_string(lanes) + "-lane vectors on this CPU");
  if (lanes == 8) evaluate_avx512(c, b);
  else if (lanes == 4) evaluate_avx2(c, b);
  else evaluate_sse2(c, b);
}

void evaluate(const HertzMindlinConstants& c, HertzMindlinBatch& b) {
  static const std::size_t widest = lanes_available(8) ? 8 : lanes_available(4) ? 4 : 2;
  evaluate_on(widest, c, b);
}

}  // namespace greenbody::dem::batch
