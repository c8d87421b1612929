// Dissipative-rule batches: the constants and the choice of width (the
// kernel itself: kernels/dissipative.cpp).
#include "dem/engine/dissipative_batch.h"

#include "dem/law/contact_law.h"

namespace greenbody::dem::batch {

DissipativeConstants DissipativeConstants::of(double effective_shear_modulus, const ContactLaw& law, double friction,
                                              double interval, bool capped) {
  DissipativeConstants c;
  c.shear_factor = 8.0 * effective_shear_modulus;  // tangential_update_for's rounding
  c.damping = law.damping_coefficient();
  c.friction = friction;
  c.interval = interval;
  c.capped = capped;
  return c;
}

void evaluate_on(std::size_t lanes, const DissipativeConstants& c, DissipativeBatch& b) {
  on_lanes(lanes, "dissipative_batch", [&](auto width) { dissipative_kernel(width, c, b); });
}

void evaluate(const DissipativeConstants& c, DissipativeBatch& b) { evaluate_on(widest_lanes(), c, b); }

}  // namespace greenbody::dem::batch
