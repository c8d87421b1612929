#include "dem/stages/fracture.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

namespace greenbody::dem {

double equivalent_plate_force(const Eigen::Matrix3d& stress, double radius) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(stress, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d s = solver.eigenvalues();  // ascending
  return 2.0 * M_PI * radius * radius / 3.0 * (s[2] - s[0]);
}

GranuleFracture::GranuleFracture(const FractureSettings& settings, const std::vector<double>& radii)
    : settings_(settings), thresholds_(radii.size()) {
  std::mt19937_64 rng(settings.seed);
  for (std::size_t i = 0; i < radii.size(); ++i) {
    double w = 1.0;
    if (settings.weibull_modulus > 0) {
      // U in (0, 1) from the top 53 bits (the same on every platform).
      const double u = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
      w = std::pow(-std::log1p(-u), 1.0 / settings.weibull_modulus);
    }
    thresholds_[i] = settings.force * std::pow(radii[i] / settings.reference_radius, settings.size_exponent) * w;
  }
}

long GranuleFracture::check(Engine& engine) {
  largest_ratio_ = 0;
  if (!settings_.enabled || thresholds_.empty()) return 0;
  engine.love_weber_stress(stress_);
  const Particles& P = engine.particles();
  long fractured = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (engine.fractured(i)) continue;
    const double ratio = equivalent_plate_force(stress_[i], P.radius[i]) / thresholds_[i];
    largest_ratio_ = std::max(largest_ratio_, ratio);
    if (ratio >= 1.0) {
      engine.fracture_particle(i, settings_.residual_fraction * thresholds_[i]);
      ++fractured;
    }
  }
  return fractured;
}

void GranuleFracture::save(binary::Writer& out) const { out.put(thresholds_); }

void GranuleFracture::load(binary::Reader& in) { in.get(thresholds_); }

}  // namespace greenbody::dem
