#include "dem/stages/die_fill.h"

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace greenbody::dem {

double DieCavity::volume() const { return M_PI * radius * radius * (top - bottom); }

double solid_volume(const std::vector<double>& radii) {
  double v = 0;
  for (const double r : radii) v += 4.0 / 3.0 * M_PI * r * r * r;
  return v;
}

std::vector<double> draw_radii(const SizeDistribution& sizes, std::size_t count, std::uint64_t seed) {
  std::vector<double> radii(count, sizes.radius);
  if (sizes.kind == SizeDistribution::Kind::monodisperse) return radii;
  // A stream of its own (seed + 1), so the positions drawn later with `seed`
  // do not depend on how many radii were rejected here.
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> ln_r(std::log(sizes.radius), sizes.log_sigma);
  const double spread = std::sqrt(sizes.max_size_ratio);
  for (double& r : radii) {
    do r = std::exp(ln_r(rng));
    while (r > sizes.radius * spread || r < sizes.radius / spread);
  }
  return radii;
}

namespace {

// Pushes a centre back inside the cavity (its surface may touch the walls).
void confine(Vec3& x, double r, const DieCavity& cavity, double margin) {
  const double rho_max = cavity.radius - r - margin;
  const double rho = std::hypot(x.x(), x.y());
  if (rho > rho_max) {
    x.x() *= rho_max / rho;
    x.y() *= rho_max / rho;
  }
  x.z() = std::clamp(x.z(), cavity.bottom + r + margin, cavity.top - r - margin);
}

}  // namespace

RandomPacking pack_randomly(const std::vector<double>& radii, const DieCavity& cavity, std::uint64_t seed,
                            int max_sweeps) {
  const std::size_t n = radii.size();
  RandomPacking p;
  p.radii = radii;
  p.centres.resize(n);
  if (n == 0) return p;
  const double r_max = *std::max_element(radii.begin(), radii.end());
  if (cavity.radius <= r_max || cavity.top - cavity.bottom <= 2 * r_max)
    throw std::runtime_error("die fill: the cavity is smaller than the largest granule");

  const double margin = 1e-6 * r_max;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    // Uniform in the disc (sqrt of the radial coordinate) and in height.
    const double rho = (cavity.radius - radii[i] - margin) * std::sqrt(u(rng));
    const double phi = 2 * M_PI * u(rng);
    const double z = cavity.bottom + radii[i] + margin + (cavity.top - cavity.bottom - 2 * (radii[i] + margin)) * u(rng);
    p.centres[i] = Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
  }

  // Cells of one largest contact distance: every overlapping pair is in
  // neighbouring cells. Pairs are pushed slightly past touching (the margin)
  // so that rounding cannot leave an overlap.
  const double cell = 2 * r_max;
  const auto key = [&](const Vec3& x) {
    const auto c = [&](double v, double lo) { return static_cast<std::int64_t>(std::floor((v - lo) / cell)); };
    return std::array<std::int64_t, 3>{c(x.x(), -cavity.radius), c(x.y(), -cavity.radius), c(x.z(), cavity.bottom)};
  };
  const auto hash = [](std::int64_t a, std::int64_t b, std::int64_t c) { return (a * 73856093) ^ (b * 19349663) ^ (c * 83492791); };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  for (int sweep = 1; sweep <= max_sweeps; ++sweep) {
    cells.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = key(p.centres[i]);
      cells[hash(k[0], k[1], k[2])].push_back(static_cast<std::uint32_t>(i));
    }
    bool overlapping = false;
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = key(p.centres[i]);
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            const auto it = cells.find(hash(k[0] + a, k[1] + b, k[2] + c));
            if (it == cells.end()) continue;
            for (const std::uint32_t j : it->second) {
              if (j <= i) continue;
              Vec3 d = p.centres[i] - p.centres[j];
              const double reach = radii[i] + radii[j];
              double dist = d.norm();
              if (dist >= reach) continue;
              overlapping = true;
              if (dist == 0) {  // coincident centres: any direction
                d = Vec3::UnitX();
                dist = 1;
              } else {
                d /= dist;
              }
              // Each moves half the overlap (plus the margin), along the centre line.
              const double push = 0.5 * (reach - dist + margin);
              p.centres[i] += push * d;
              p.centres[j] -= push * d;
              confine(p.centres[i], radii[i], cavity, margin);
              confine(p.centres[j], radii[j], cavity, margin);
            }
          }
    }
    p.sweeps = sweep;
    if (!overlapping) break;
    if (sweep == max_sweeps)
      throw std::runtime_error("die fill: granules still overlap after " + std::to_string(max_sweeps) +
                               " rearrangement sweeps; the fill density is too high for a random packing "
                               "(keep the volume fraction D_fill/D_part below about 0.55)");
  }

  // The smallest gap, by brute force over the cell neighbours (a check, not a search).
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = p.centres[i];
    gap = std::min({gap, cavity.radius - std::hypot(x.x(), x.y()) - radii[i], x.z() - radii[i] - cavity.bottom,
                    cavity.top - x.z() - radii[i]});
    const auto k = key(x);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int c = -1; c <= 1; ++c) {
          const auto it = cells.find(hash(k[0] + a, k[1] + b, k[2] + c));
          if (it == cells.end()) continue;
          for (const std::uint32_t j : it->second)
            if (j > i) gap = std::min(gap, (x - p.centres[j]).norm() - radii[i] - radii[j]);
        }
  }
  p.smallest_gap = gap;
  return p;
}

}  // namespace greenbody::dem
