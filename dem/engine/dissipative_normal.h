#pragma once
// The scalar half of a dissipative-rule batch (dissipative_batch.h): one
// contact's normal branch (contact_law.h's normal_update, and the stiffness
// evaluate_with's normal damping takes) into its lane. Kept apart from the
// batch header, which the kernel files include (no Eigen there).
#include <algorithm>
#include <cstddef>

#include "dem/engine/dissipative_batch.h"
#include "dem/law/contact_law.h"

namespace greenbody::dem::batch {

// Advances the history's normal part to approach h and fills lane c; the
// kernel does the rest (the shear spring of the history is gathered apart).
// Returns whether the bond broke in tension (the contact then separates).
template <class Normal>
bool normal_branch_into(const Normal& normal, const ContactPair& pair, double h, bool damped, ContactHistory& history,
                        DissipativeBatch& b, std::size_t c) {
  static_assert(Normal::tangential_rule == TangentialRule::dissipative && Normal::can_bond);
  ContactResponse r;
  const double tension = detail::normal_update(normal, pair, h, history, r);
  const bool separated = r.branch == Branch::separated;
  const bool bonded = !separated && history.bond == BondState::intact;
  const double f = bonded ? history.bond_strength_fraction() : 0.0;
  b.normal_force[c] = r.normal_force;
  b.damping_stiffness[c] = separated || !damped                ? 0.0
                           : r.branch == Branch::loading        ? r.normal_stiffness
                                                                : history.unloading.elastic_stiffness();
  // tangential_update_for: while bonded the area made at h_max carries the shear
  b.shear_radius[c] = bonded ? std::max(r.contact_radius, f * history.unloading.contact_radius_max) : r.contact_radius;
  b.separated[c] = separated;
  b.in_tension[c] = r.branch == Branch::tension;
  b.bonded[c] = bonded;
  b.strength_fraction[c] = f;
  b.pull_off_force[c] = history.bond_envelope.pull_off_force;
  b.tangential_strength[c] = history.bond_envelope.tangential_strength;
  b.tension[c] = tension;
  return r.bond_broke;
}

}  // namespace greenbody::dem::batch
