#pragma once
// What the material fit needs from a simulator of the plate test: given a
// batch of (material, granule diameter, h_max) runs, the force–approach curve
// of each, loading to h_max and unloading to zero force. A batch, so that the
// runs of one Jacobian can go to all cores at once (fem runs in processes).
#include <string>
#include <vector>

namespace greenbody::calibrate {

// The granule materials the plate test can identify, both with linear
// isotropic hardening of the (uniaxial) yield stress Y = sigma_y0 + H eps_p:
// j2 — plastically incompressible, the material of the bundled granule data
// (granule-tests README); deshpande_fleck — the porous granule of
// fem/material/deshpande_fleck.h, whose yield surface also closes on the
// pressure axis (shape alpha; alpha -> 0 is J2 with the same Y). The initial
// relative density D0 is only reported by the fem model (it feeds back into
// neither Y nor the elastic constants), so it is given, not fitted.
enum class MaterialModel { j2, deshpande_fleck };
const char* model_name(MaterialModel model);  // the fem's material.model value

struct PlateMaterial {
  double youngs_modulus = 1e9;    // E [Pa]
  double poisson_ratio = 0.3;     // nu
  double yield_stress = 5e6;      // sigma_y0 [Pa]
  double hardening_modulus = 0;   // H [Pa]
  MaterialModel model = MaterialModel::j2;
  double yield_surface_alpha = 0;          // deshpande_fleck: alpha
  double initial_relative_density = 0.48;  // deshpande_fleck: D0 (Powder A, DESIGN.md)

  bool operator==(const PlateMaterial& o) const {
    return youngs_modulus == o.youngs_modulus && poisson_ratio == o.poisson_ratio && yield_stress == o.yield_stress &&
           hardening_modulus == o.hardening_modulus && model == o.model &&
           (model == MaterialModel::j2 ||
            (yield_surface_alpha == o.yield_surface_alpha && initial_relative_density == o.initial_relative_density));
  }
};
using J2Material = PlateMaterial;  // the name from before the porous model

struct PlateRun {
  J2Material material;
  double diameter = 0;  // [m]
  double h_max = 0;     // plate approach to load to [m]
};

// A simulated curve, split at h_max; both branches in increasing h, the
// unloading one from the residual approach (F = 0) up to h_max.
struct PlateCurve {
  std::vector<double> load_h, load_F;
  std::vector<double> unload_h, unload_F;
  // Force at approach h on the loading (or unloading) branch, linear between
  // samples; on unloading zero below the residual approach.
  // Loading below the first sample (h_1, F_1): zero at h <= 0, and in between
  // the power law F_1 (h/h_1)^n through that sample (small_approach_exponent);
  // beyond the last sample, its force.
  double loading_force(double h) const;
  // n of the loading branch below its first sample: the log slope of the first
  // FE segment, within [1, 3/2] (see plate_model.cpp).
  double small_approach_exponent() const;
  double unloading_force(double h) const;
};

class PlateTestModel {
 public:
  virtual ~PlateTestModel() = default;
  virtual std::vector<PlateCurve> run(const std::vector<PlateRun>& batch) = 0;
  virtual std::string name() const = 0;
};

}  // namespace greenbody::calibrate
