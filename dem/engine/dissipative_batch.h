#pragma once
// The families with the dissipative tangential rule (ElasticPlasticAdhesive
// and Tabulated: elastic–plastic with bonds) for a batch of touching particle
// pairs (pair_batch.h says why). Their normal branch (virgin loading with a
// table lookup, elastic unloading, bonded tension with damage) is a chain of
// branches per contact, so the engine evaluates it contact by contact
// (normal_update, contact_law.h) and leaves its results in the batch; the
// kernel then does the rest in lanes: the kinematics, the normal damping, the
// tangential rule (tangential_update_for<dissipative, true>: spring rotated
// with the contact plane, rescaled by min(1, k_t/k_old), Coulomb plus bonded
// cap, the bond's combined failure), the fracture cap, force and torques.
//
// The same bits as the scalar law and the engine's scalar loop, operation for
// operation (lanes.h); EngineBatch.* compares both paths bit for bit.
#include <cstddef>

#include "dem/engine/pair_batch.h"

namespace greenbody::dem::batch {

struct DissipativeConstants : StepConstants {
  double shear_factor = 0;  // 8 G*: k_t = 8 G* a_t (tangential_update_for's rounding)
};

struct DissipativeBatch : PairBatch<64> {  // ~22 KB
  DissipativeBatch() {}  // unconstructed, as PairBatch (not an aggregate: `{}` would zero 22 KB)
  // From the normal branch (the engine, per contact): the normal force
  // before damping, the stiffness its damping uses (evaluate_with; 0: none),
  // the shear radius a_t (the bonded radius while bonded) and, while bonded,
  // the bond's strength fraction f, pull-off and tangential strengths and the
  // tension it carries. Flags are 1 or 0.
  alignas(64) double normal_force[capacity], damping_stiffness[capacity], shear_radius[capacity];
  alignas(64) double separated[capacity], in_tension[capacity], bonded[capacity];
  alignas(64) double strength_fraction[capacity], pull_off_force[capacity], tangential_strength[capacity];
  alignas(64) double tension[capacity];
  // The shear spring, read and rewritten.
  alignas(64) double ftx[capacity], fty[capacity], ftz[capacity], k_t[capacity];
  // Out: 1 where the spring broke the bond (combined failure).
  alignas(64) double bond_broke[capacity];
};

// The kernel on the batch's contacts (count > 0), on the widest vectors the CPU has.
void evaluate(const DissipativeConstants& constants, DissipativeBatch& batch);
// The same on `lanes` = 2, 4 or 8 (if lanes_available, lane_dispatch.h), for the tests.
void evaluate_on(std::size_t lanes, const DissipativeConstants& constants, DissipativeBatch& batch);
// The kernel of each width (kernels/dissipative.cpp, one object file per ISA).
void dissipative_kernel(Lanes<2>, const DissipativeConstants& constants, DissipativeBatch& batch);
void dissipative_kernel(Lanes<4>, const DissipativeConstants& constants, DissipativeBatch& batch);
void dissipative_kernel(Lanes<8>, const DissipativeConstants& constants, DissipativeBatch& batch);

}  // namespace greenbody::dem::batch
