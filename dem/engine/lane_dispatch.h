#pragma once
// Which vector width the CPU has, and the call of a kernel on it. Not for
// the kernel files (lanes.h): an inline function compiled there with
// AVX-512 could serve every caller.
#include <cstddef>
#include <stdexcept>
#include <string>

#include "dem/engine/pair_batch.h"

namespace greenbody::dem::batch {

// Whether the CPU has vectors of `lanes` = 2 (always), 4 (AVX2) or 8 (AVX-512F and DQ) doubles.
inline bool lanes_available(std::size_t lanes) {
  if (lanes == 2) return true;
  if (lanes == 4) return __builtin_cpu_supports("avx2");
  if (lanes == 8) return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  return false;
}
inline std::size_t widest_lanes() {
  static const std::size_t widest = lanes_available(8) ? 8 : lanes_available(4) ? 4 : 2;
  return widest;
}

// Calls run(Lanes<W>{}) for `lanes` = W = 2, 4 or 8; throws if the CPU lacks them.
template <class Run>
void on_lanes(std::size_t lanes, const char* kernel, const Run& run) {
  if (!lanes_available(lanes))
    throw std::invalid_argument(std::string(kernel) + ": no " + std::to_string(lanes) + "-lane vectors on this CPU");
  if (lanes == 8) run(Lanes<8>{});
  else if (lanes == 4) run(Lanes<4>{});
  else run(Lanes<2>{});
}

}  // namespace greenbody::dem::batch
