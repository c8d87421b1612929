#pragma once
// Hertz–Mindlin (HertzNormal with the LIGGGHTS tangential rule, no bonds)
// evaluated for a batch of touching particle pairs, several contacts at a
// time (pair_batch.h says why).
//
// The same bits as the scalar law (contact_law.h: normal_update for a family
// that retraces loading and cannot bond, the damping of evaluate_with,
// tangential_update_for<liggghts, false>) and the engine's kinematics, force
// and torques (engine.cpp), operation for operation (lanes.h). The test
// EngineBatch.* compares both paths bit for bit.
#include <cstddef>

#include "dem/engine/pair_batch.h"

namespace greenbody::dem {
class HertzNormal;
}  // namespace greenbody::dem

namespace greenbody::dem::batch {

// The law's numbers, the same roundings as HertzNormal and ContactLaw.
struct HertzMindlinConstants : StepConstants {
  double force_factor = 0;      // (4/3) E*: F = ((4/3) E* a) h
  double stiffness_factor = 0;  // 2 E*: k_n = 2 E* a
  double shear_factor = 0;      // 8 G*: k_t = 8 G* a
  static HertzMindlinConstants of(const HertzNormal& normal, const StepConstants& step);
};

// The pair's inputs and outputs (pair_batch.h) and its history, which the
// kernel overwrites in place.
struct HertzMindlinBatch : PairBatch<64> {  // ~17 KB, in L1
  HertzMindlinBatch() {}  // unconstructed, as PairBatch (not an aggregate: `{}` would zero 17 KB)
  alignas(64) double h_max[capacity], ftx[capacity], fty[capacity], ftz[capacity], k_t[capacity];
};

// Evaluates the batch's contacts (count > 0) on the widest vectors the CPU has.
void evaluate(const HertzMindlinConstants& constants, HertzMindlinBatch& batch);
// The same on `lanes` = 2, 4 or 8 (if lanes_available, lane_dispatch.h), for the tests that
// compare every width.
void evaluate_on(std::size_t lanes, const HertzMindlinConstants& constants, HertzMindlinBatch& batch);
// The kernel of each width (kernels/hertz_mindlin.cpp, one object file per ISA).
void hertz_mindlin_kernel(Lanes<2>, const HertzMindlinConstants& constants, HertzMindlinBatch& batch);
void hertz_mindlin_kernel(Lanes<4>, const HertzMindlinConstants& constants, HertzMindlinBatch& batch);
void hertz_mindlin_kernel(Lanes<8>, const HertzMindlinConstants& constants, HertzMindlinBatch& batch);

}  // namespace greenbody::dem::batch
