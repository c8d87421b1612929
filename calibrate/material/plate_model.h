#pragma once
// What the material fit needs from a simulator of the plate test: given a
// batch of (material, granule diameter, h_max) runs, the force–approach curve
// of each, loading to h_max and unloading to zero force. A batch, so that the
// runs of one Jacobian can go to all cores at once (fem runs in processes).
#include <string>
#include <vector>

namespace greenbody::calibrate {

// J2 with linear isotropic hardening sigma_y = sigma_y0 + H eps_p, the
// material of the bundled granule data (granule-tests README).
struct J2Material {
  double youngs_modulus = 1e9;    // E [Pa]
  double poisson_ratio = 0.3;     // nu
  double yield_stress = 5e6;      // sigma_y0 [Pa]
  double hardening_modulus = 0;   // H [Pa]
};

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
  double loading_force(double h) const;
  double unloading_force(double h) const;
};

class PlateTestModel {
 public:
  virtual ~PlateTestModel() = default;
  virtual std::vector<PlateCurve> run(const std::vector<PlateRun>& batch) = 0;
  virtual std::string name() const = 0;
};

}  // namespace greenbody::calibrate
