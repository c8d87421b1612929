#pragma once
// Geometrically and materially linear isotropic elasticity: sigma = lambda tr(eps) 1
// + 2 mu eps with eps = sym(F - 1) (hoop: F_tt - 1 = u_r / r). Not a model for
// granules: it exists to verify the discretisation against small-strain
// theory (Hertz) separately from finite-strain effects.
#include "fem/material/material.h"

namespace greenbody::fem {

class LinearElastic final : public Material {
 public:
  LinearElastic(double youngs_modulus, double poisson_ratio);
  bool update(const AxiF& F, const History& old, History& updated, Response& out,
              UpdateMode mode = UpdateMode::automatic) const override;
  std::string name() const override { return "linear_elastic"; }
  double shear_modulus() const override { return G_; }
  double bulk_modulus() const override { return K_; }
  bool small_strain() const override { return true; }

 private:
  double G_, K_;
};

}  // namespace greenbody::fem
