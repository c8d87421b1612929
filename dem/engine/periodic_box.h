#pragma once
// The simulation box: periodic in any of x, y, z with the box [0, L) in a
// periodic direction, open (walls or nothing) in the others.
//
// Positions in a periodic direction are wrapped back into [0, L) after every
// drift (not only at neighbour rebuilds), so a trajectory does not depend on
// when the lists were rebuilt. Pair separations use the minimum image
// convention (Allen & Tildesley 1987, sec. 1.5.2), valid because the cell
// list guarantees L >= 3 cutoffs in a periodic direction.
#include <array>
#include <cmath>
#include <limits>

#include "dem/law/contact.h"

namespace greenbody::dem {

struct PeriodicBox {
  std::array<bool, 3> periodic{false, false, false};
  Vec3 length = Vec3::Zero();  // L in the periodic directions [m]

  static PeriodicBox periodic_xy(double length_x, double length_y) {
    PeriodicBox b;
    b.periodic = {true, true, false};
    b.length = Vec3(length_x, length_y, 0.0);
    return b;
  }

  // The image of the separation d = x_i - x_j closest to zero. |d_k| < L_k
  // holds for wrapped positions, so one shift suffices (no rounding function,
  // exact in floating point).
  Vec3 minimum_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k) {
      if (!periodic[k]) continue;
      const double L = length[k];
      if (d[k] > 0.5 * L)
        d[k] -= L;
      else if (d[k] < -0.5 * L)
        d[k] += L;
    }
    return d;
  }
  // Back into [0, L) after a drift shorter than L.
  void wrap(Vec3& x) const {
    for (int k = 0; k < 3; ++k) {
      if (!periodic[k]) continue;
      if (x[k] >= length[k])
        x[k] -= length[k];
      else if (x[k] < 0)
        x[k] += length[k];
    }
  }
};

// PeriodicBox::minimum_image and wrap with the box's half lengths held by
// value: the force loop, the drift and the list build call them for every
// candidate pair and particle, and through a reference to the settings they
// would be re-read after every store (the compiler cannot rule out
// aliasing). The same
// arithmetic, so the same results bit for bit, with fewer tests per call: an
// open direction gets half = +inf and lower bound -inf (never shifted, no
// flag to test), and one |d| > L/2 test per component selects the shift
// d - copysign(L, d) (= d - L or d + L, exactly). A branch, not a select:
// the shifts are rare and well predicted.
struct FastBox {
  explicit FastBox(const PeriodicBox& box) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const bool p = box.periodic[k];
      length[k] = p ? box.length[k] : 0.0;
      half[k] = p ? 0.5 * box.length[k] : inf;
      upper[k] = p ? box.length[k] : inf;
      lower[k] = p ? 0.0 : -inf;
    }
  }
  // Component by component in scalars (the same arithmetic): changing one
  // lane of a Vec3 made GCC round-trip it through the stack on every list
  // entry of the force loop.
  static double image(double d, double half, double length) {
    return std::abs(d) > half ? d - std::copysign(length, d) : d;
  }
  Vec3 minimum_image(const Vec3& d) const {
    return Vec3(image(d.x(), half[0], length[0]), image(d.y(), half[1], length[1]), image(d.z(), half[2], length[2]));
  }
  void wrap(Vec3& x) const {
    for (int k = 0; k < 3; ++k) {
      if (x[k] >= upper[k])
        x[k] -= length[k];
      else if (x[k] < lower[k])
        x[k] += length[k];
    }
  }
  double length[3], half[3], upper[3], lower[3];
};

}  // namespace greenbody::dem
