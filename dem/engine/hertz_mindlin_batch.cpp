// Hertz–Mindlin batches: the constants and the choice of width (the kernel
// itself: kernels/hertz_mindlin.cpp).
#include "dem/engine/hertz_mindlin_batch.h"

#include "dem/engine/lane_dispatch.h"

#include "dem/law/normal_models.h"

namespace greenbody::dem::batch {

HertzMindlinConstants HertzMindlinConstants::of(const HertzNormal& normal, const StepConstants& step) {
  HertzMindlinConstants c;
  static_cast<StepConstants&>(c) = step;
  c.force_factor = 4.0 / 3.0 * normal.effective_modulus();  // HertzNormal::loading's roundings
  c.stiffness_factor = 2.0 * normal.effective_modulus();
  c.shear_factor = 8.0 * normal.effective_shear_modulus();
  return c;
}

void evaluate_on(std::size_t lanes, const HertzMindlinConstants& c, HertzMindlinBatch& b) {
  on_lanes(lanes, "hertz_mindlin_batch", [&](auto width) { hertz_mindlin_kernel(width, c, b); });
}

void evaluate(const HertzMindlinConstants& c, HertzMindlinBatch& b) { evaluate_on(widest_lanes(), c, b); }

}  // namespace greenbody::dem::batch
