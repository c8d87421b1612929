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

}  // namespace greenbody::dem
