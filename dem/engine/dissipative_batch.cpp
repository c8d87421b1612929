// Dissipative-rule batches: the choice of width (the kernel itself:
// kernels/dissipative.cpp).
#include "dem/engine/dissipative_batch.h"

#include "dem/engine/lane_dispatch.h"


namespace greenbody::dem::batch {

void evaluate_on(std::size_t lanes, const DissipativeConstants& c, DissipativeBatch& b) {
  on_lanes(lanes, "dissipative_batch", [&](auto width) { dissipative_kernel(width, c, b); });
}

void evaluate(const DissipativeConstants& c, DissipativeBatch& b) { evaluate_on(widest_lanes(), c, b); }

}  // namespace greenbody::dem::batch
