#pragma once
// Porous granule: finite-strain Deshpande-Fleck self-similar foam plasticity
// (Deshpande & Fleck, "Isotropic constitutive models for metallic foams",
// J. Mech. Phys. Solids 48 (2000) 1253-1283), in Kirchhoff stress with Hencky
// elasticity and the exponential-map return of fem/material/j2_hencky.h.
//
// Yield surface, associated flow:
//   Phi = sigma_hat - Y(eps_hat_p) <= 0,
//   sigma_hat^2 = (sigma_e^2 + alpha^2 sigma_m^2) / (1 + (alpha/3)^2),
// sigma_e the von Mises and sigma_m the mean (Kirchhoff) stress. The
// normalisation makes sigma_hat the uniaxial stress in uniaxial loading, so Y
// is the uniaxial (compression) yield curve and eps_hat_p, the plastic strain
// work-conjugate to sigma_hat, is the axial plastic strain in uniaxial
// compression. alpha sets the shape of the ellipse: hydrostatic yield
// p_c = Y sqrt(1 + (alpha/3)^2) / alpha, plastic Poisson ratio in uniaxial
// compression nu_p = (1/2 - (alpha/3)^2) / (1 + (alpha/3)^2);
// alpha = 0 is J2 (plastically incompressible).
//
// Choices (kept simple on purpose, as the issue allows):
// - Hardening: Y = Y(eps_hat_p) from the same Hardening laws as J2 (DF 2000
//   use the measured uniaxial curve the same way), so that alpha -> 0 is J2
//   with the same Y exactly; it is not a function of the density.
// - Relative density: D = D0 exp(-eps_v_p), eps_v_p = ln J_p the plastic
//   volumetric log strain (J_p = det F_p), stored in History::internal; mass
//   conservation of the granule's solid skeleton. D is reported, it does not
//   feed back into Y or the elastic constants, and it is not capped at 1
//   (the foam surface has no locking at full density).
// - Elastic constants E, nu constant (independent of D).
// - The surface is symmetric in sigma_m: the granule also yields in
//   hydrostatic tension (dilates) at p_c.
//
// Return map: coaxial in the principal space of the logarithmic trial strain.
// With the multiplier x = dgamma / sigma_hat the corrected stress is
//   s = s_tr / (1 + 3 G x / beta),  sigma_m = sigma_m_tr / (1 + K alpha^2 x / beta),
// beta = 1 + (alpha/3)^2, and one scalar equation
//   g(x) = sigma_hat(x) - Y(eps_hat_n + x sigma_hat(x)) = 0
// remains; g is strictly decreasing for non-softening Y (safeguarded Newton).
// Consistent tangent: forward-mode AD of the algorithm (fem/material/dual.h),
// the local solve differentiated by one AD Newton step at the root.
#include <memory>

#include "fem/material/hardening.h"
#include "fem/material/material.h"

namespace greenbody::fem {

class DeshpandeFleck final : public Material {
 public:
  // alpha >= 0 (yield-surface shape), D0 in (0, 1] the relative density of the
  // virgin granule, hardening: Y(eps_hat_p) (uniaxial compression curve).
  DeshpandeFleck(double youngs_modulus, double poisson_ratio, double alpha, double initial_relative_density,
                 std::shared_ptr<const Hardening> hardening);

  bool update(const AxiF& F, const History& old, History& updated, Response& out,
              UpdateMode mode = UpdateMode::automatic) const override;
  std::string name() const override { return "deshpande_fleck"; }
  double shear_modulus() const override { return G_; }
  double bulk_modulus() const override { return K_; }

  double alpha() const { return alpha_; }
  double initial_relative_density() const { return D0_; }
  // Current relative density of the granule material at a quadrature point.
  double relative_density(const History& h) const;
  // Plastic volumetric log strain ln J_p (> 0: dilation) of a history.
  static double plastic_volumetric_strain(const History& h) { return h.internal; }

 private:
  double G_, K_, alpha_, D0_;
  std::shared_ptr<const Hardening> hardening_;
};

}  // namespace greenbody::fem
