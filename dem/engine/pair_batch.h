#pragma once
// What every batch kernel (hertz_mindlin_batch.h, dissipative_batch.h) reads
// of a touching particle pair and writes back: structure of arrays, one slot
// per contact in the order the engine's force loop met them.
//
// Why batches: one contact is a chain of some 200 dependent operations with
// several square roots and divisions (distance, normal, contact radius, the
// dampings, the spring rescale), longer than the out-of-order window, so a
// scalar loop waits on latency, one contact after the other. A kernel works
// on several independent contacts per operation (GCC vector extensions, 8
// lanes with AVX-512 (F and DQ), 4 with AVX2, else 2 with SSE2, chosen at run time):
// the chain is paid once per group of lanes.
#include <cstddef>
#include <cstdint>

namespace greenbody::dem::batch {

// What every kernel takes besides its family's numbers.
struct StepConstants {
  double damping = 0;   // the law's damping coefficient (0: none)
  double friction = 0;  // Coulomb coefficient mu
  double interval = 0;  // the step: tangential increment = interval x v_t
  bool capped = false;  // the batch carries fracture caps (cap[])
};

template <std::size_t N>
struct PairBatch {
  static constexpr std::size_t capacity = N;  // a multiple of every lane count
  std::size_t count = 0;
  std::uint32_t entry[N];    // list entry k
  std::uint32_t row[N];      // body 1 (the row's particle)
  std::uint32_t partner[N];  // body 2
  // inputs
  alignas(64) double dx[N], dy[N], dz[N];  // minimum image of x_1 - x_2
  alignas(64) double r2[N], reach[N];      // |d|^2, R_1 + R_2
  alignas(64) double radius_1[N], radius_2[N];
  alignas(64) double effective_radius[N], effective_mass[N];
  alignas(64) double rvx[N], rvy[N], rvz[N];  // v_1 - v_2
  alignas(64) double w1x[N], w1y[N], w1z[N];
  alignas(64) double w2x[N], w2y[N], w2z[N];
  alignas(64) double cap[N];  // min of the two granules' fracture caps (when the constants say capped)
  // outputs: force on body 1, torque contributions on body 1 (to subtract) and body 2
  alignas(64) double fx[N], fy[N], fz[N];
  alignas(64) double t1x[N], t1y[N], t1z[N];
  alignas(64) double t2x[N], t2y[N], t2z[N];

  PairBatch() {}  // the arrays are left unconstructed: the engine fills what it uses, per call
  bool full() const { return count == N; }
};

// The width as a type: each kernel is one overload per width, defined in its
// own object file compiled for that ISA (kernels/, dem/CMakeLists.txt).
template <std::size_t W>
struct Lanes {
  static constexpr std::size_t value = W;
};

}  // namespace greenbody::dem::batch
