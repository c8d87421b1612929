#pragma once
// Hertz–Mindlin (HertzNormal with the LIGGGHTS tangential rule, no bonds)
// evaluated for a batch of touching particle pairs, several contacts at a time.
//
// Why: one contact is a chain of about 200 dependent operations with four
// square roots and four divisions (distance, normal, contact radius, both
// dampings, the spring rescale), longer than the out-of-order window, so the
// scalar loop waits on latency, one contact after the other. Here every
// operation works on several independent contacts (GCC vector extensions,
// hertz_mindlin_batch.cpp: 8 lanes with AVX-512, 4 with AVX2, else 2 with
// SSE2, chosen at run time): the chain is paid once per group of lanes.
//
// The same bits as the scalar law (contact_law.h: normal_update for a family
// that retraces loading and cannot bond, the damping of evaluate_with,
// tangential_update_for<liggghts, false>) and the engine's kinematics, force
// and torques (engine.cpp), operation for operation: every product, sum,
// division and square root is the scalar one in the scalar's order (Eigen's
// 3-vector dot is (x0 y0 + x1 y1) + x2 y2, its cross the textbook formula),
// and each branch is a per-lane select of what the scalar would have
// computed. The test EngineBatch.* compares both paths bit for bit.
#include <cstddef>
#include <cstdint>

namespace greenbody::dem::batch {

// The law's numbers, the same roundings as HertzNormal and ContactLaw.
struct HertzMindlinConstants {
  double force_factor = 0;      // (4/3) E*: F = ((4/3) E* a) h
  double stiffness_factor = 0;  // 2 E*: k_n = 2 E* a
  double shear_factor = 0;      // 8 G*: k_t = 8 G* a
  double damping = 0;           // the law's damping coefficient (0: none)
  double friction = 0;          // Coulomb coefficient mu
  double interval = 0;          // the step: tangential increment = interval x v_t
  bool capped = false;          // the batch carries fracture caps (cap[])
};

// Structure of arrays, one slot per contact in the order the force loop met
// them. Inputs: the pair's geometry and motion and its history; the kernel
// overwrites the history in place and fills the outputs.
struct HertzMindlinBatch {
  static constexpr std::size_t capacity = 64;  // a multiple of every lane count; ~17 KB, in L1
  std::size_t count = 0;
  std::uint32_t entry[capacity];  // list entry k
  std::uint32_t row[capacity];    // body 1 (the row's particle)
  std::uint32_t partner[capacity];  // body 2
  // inputs
  alignas(64) double dx[capacity], dy[capacity], dz[capacity];  // minimum image of x_1 - x_2
  alignas(64) double r2[capacity], reach[capacity];             // |d|^2, R_1 + R_2
  alignas(64) double radius_1[capacity], radius_2[capacity];
  alignas(64) double effective_radius[capacity], effective_mass[capacity];
  alignas(64) double rvx[capacity], rvy[capacity], rvz[capacity];  // v_1 - v_2
  alignas(64) double w1x[capacity], w1y[capacity], w1z[capacity];
  alignas(64) double w2x[capacity], w2y[capacity], w2z[capacity];
  alignas(64) double cap[capacity];  // min of the two granules' caps (constants.capped)
  // history, read and rewritten
  alignas(64) double h_max[capacity], ftx[capacity], fty[capacity], ftz[capacity], k_t[capacity];
  // outputs: force on body 1, torque contributions on body 1 (to subtract) and body 2
  alignas(64) double fx[capacity], fy[capacity], fz[capacity];
  alignas(64) double t1x[capacity], t1y[capacity], t1z[capacity];
  alignas(64) double t2x[capacity], t2y[capacity], t2z[capacity];

  bool full() const { return count == capacity; }
  // Fills the slots after the last contact up to a multiple of `lanes` with
  // copies of it (finite numbers, results never read).
  void pad(std::size_t lanes);
};

// Evaluates the batch's contacts (count > 0) on the widest vectors the CPU has.
void evaluate(const HertzMindlinConstants& constants, HertzMindlinBatch& batch);
// The same on `lanes` = 2, 4 or 8 (4, 8: if the CPU has AVX2, AVX-512F; see
// lanes_available), for the tests that compare every width.
void evaluate_on(std::size_t lanes, const HertzMindlinConstants& constants, HertzMindlinBatch& batch);
bool lanes_available(std::size_t lanes);

}  // namespace greenbody::dem::batch
