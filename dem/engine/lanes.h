#pragma once
// Vectors of contacts for the batch kernels (kernels/*.cpp): GCC vector
// types of W doubles, 3-vectors of them, and the steps every family shares
// (the pair's kinematics; the fracture cap, force and torques). Include only
// from a kernel file: those are compiled with -fno-math-errno (sqrt on
// vectors becomes sqrtpd, not a call per lane; the same results) and
// -ffp-contract=off (no fused multiply-add where the ISA offers one: the
// scalar roundings on every width).
//
// Each operation is the scalar code's (engine.cpp, contact_law.h) in the
// scalar order: Eigen's 3-vector dot is (x0 y0 + x1 y1) + x2 y2, its cross
// the textbook formula, and a branch is a per-lane select of what the scalar
// would have computed.
#include <cstddef>
#include <cstring>
#include <limits>

#include "dem/engine/pair_batch.h"

// Vectors wider than the baseline registers: GCC warns that they would be
// passed in memory between functions; everything here is inlined.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace greenbody::dem::batch::lanes {
// Internal to each kernel file: every kernel file is compiled once per width
// with that width's ISA (-mavx512f -mavx512dq, -mavx2, the baseline; see
// dem/CMakeLists.txt), so nothing here may be shared between those files
// (an inline function emitted by the AVX-512 object could otherwise serve a
// CPU without it). Per-file ISA flags, not target("...") attributes: GCC
// lowers a vector comparison's mask in a helper for the helper's own ISA
// before the helper is inlined, and on the baseline ISA that is lane by lane.
namespace {

#define GB_INLINE [[gnu::always_inline]] inline

template <std::size_t W>
struct Width {
  typedef double V __attribute__((vector_size(W * sizeof(double))));
};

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
// std::min(a, b) and std::max(a, b) exactly: (b < a) ? b : a and (a < b) ? b : a.
template <class V>
GB_INLINE V min(const V& a, const V& b) {
  return b < a ? b : a;
}
template <class V>
GB_INLINE V max(const V& a, const V& b) {
  return a < b ? b : a;
}

template <class V>
struct Vec3Of {
  V x, y, z;
};
template <class V>
GB_INLINE Vec3Of<V> load3(const double* x, const double* y, const double* z, std::size_t g) {
  return {load<V>(x + g), load<V>(y + g), load<V>(z + g)};
}
template <class V>
GB_INLINE void store3(double* x, double* y, double* z, std::size_t g, const Vec3Of<V>& a) {
  store(x + g, a.x);
  store(y + g, a.y);
  store(z + g, a.z);
}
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
template <class V>
GB_INLINE Vec3Of<V> zero3() {
  return {V{}, V{}, V{}};
}

// engine.cpp's contact_kinematics for the group of lanes at g: approach,
// unit normal, approach rate, tangential velocity and increment.
template <class V, std::size_t N>
struct PairKinematics {
  V h, approach_rate;
  Vec3Of<V> n, v_t, increment;
  GB_INLINE PairKinematics(const PairBatch<N>& b, std::size_t g, double interval) {
    const Vec3Of<V> d = load3<V>(b.dx, b.dy, b.dz, g);
    const V distance = sqrt(load<V>(b.r2 + g));
    h = load<V>(b.reach + g) - distance;
    n = d / distance;
    const V arm_1 = load<V>(b.radius_1 + g) - 0.5 * h, arm_2 = load<V>(b.radius_2 + g) - 0.5 * h;
    const Vec3Of<V> w_1 = load3<V>(b.w1x, b.w1y, b.w1z, g), w_2 = load3<V>(b.w2x, b.w2y, b.w2z, g);
    const Vec3Of<V> v_contact = load3<V>(b.rvx, b.rvy, b.rvz, g) - cross(arm_1 * w_1 + arm_2 * w_2, n);
    const V v_normal = dot(v_contact, n);
    approach_rate = -v_normal;
    v_t = v_contact - v_normal * n;
    increment = interval * v_t;
  }
};

// The end of every contact (engine.cpp): a fractured granule's force scaled
// onto its cap (cap_force), then the force on body 1 and the torques with the
// arm R - h/2 on each body, stored in the batch's outputs.
template <class V, std::size_t N>
GB_INLINE void store_force_and_torques(bool capped, PairBatch<N>& b, std::size_t g, const PairKinematics<V, N>& k,
                                       V normal_force, Vec3Of<V> tangential_force) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (capped) {
    const V cap = load<V>(b.cap + g);
    const V magnitude2 = normal_force * normal_force + dot(tangential_force, tangential_force);
    const MaskOf<V> over = (cap < inf) & (magnitude2 > cap * cap);
    const V scale = cap / sqrt(magnitude2);
    normal_force = select(over, normal_force * scale, normal_force);
    tangential_force = select(over, tangential_force * scale, tangential_force);
  }
  const Vec3Of<V> force = normal_force * k.n + tangential_force;
  const Vec3Of<V> normal_cross_force = cross(k.n, tangential_force);
  const V half_approach = 0.5 * k.h;
  store3(b.fx, b.fy, b.fz, g, force);
  store3(b.t1x, b.t1y, b.t1z, g, (load<V>(b.radius_1 + g) - half_approach) * normal_cross_force);
  store3(b.t2x, b.t2y, b.t2z, g, (load<V>(b.radius_2 + g) - half_approach) * normal_cross_force);
}

// Fills a batch's slots after the last contact up to a multiple of `lanes`
// with copies of it (finite numbers, results never read): the pair's inputs
// and the given fields of the family's batch.
template <std::size_t N, std::size_t M>
GB_INLINE void pad(PairBatch<N>& b, std::size_t lanes, double* const (&more)[M]) {
  double* const inputs[] = {b.dx,  b.dy,  b.dz,  b.r2,  b.reach, b.radius_1, b.radius_2, b.effective_radius,
                            b.effective_mass, b.rvx, b.rvy, b.rvz, b.w1x, b.w1y, b.w1z, b.w2x, b.w2y, b.w2z,
                            b.cap};
  for (std::size_t c = b.count; c % lanes != 0; ++c) {
    for (double* f : inputs) f[c] = f[b.count - 1];
    for (double* f : more) f[c] = f[b.count - 1];
  }
}

}  // namespace
}  // namespace greenbody::dem::batch::lanes
