#pragma once
// Finite-strain J2 elastoplasticity, multiplicative F = Fe Fp, Hencky
// (logarithmic) elasticity, exponential-map return mapping (Simo 1992;
// de Souza Neto, Peric & Owen 2008, ch. 14):
//   b_e^trial = F C_p^{-1}_n F^T,  eps^trial = 1/2 ln b_e^trial,
//   tau = K tr(eps_e) 1 + 2 G dev(eps_e),
//   radial return in log-strain space: q^trial - 3 G dgamma = sigma_y(eps_p_n + dgamma),
//   b_e^{n+1} = exp(2 eps_e),  C_p^{-1}_{n+1} = F^{-1} b_e^{n+1} F^{-T}.
// Axisymmetric block structure: the 2x2 r-z block logarithm/exponential are
// closed-form (log A = alpha 1 + beta A with alpha, beta smooth in the
// invariants, series near equal eigenvalues), the hoop direction is principal.
// The consistent tangent d tau / d F is the exact derivative of this algorithm,
// computed by forward-mode AD (fem/material/dual.h); for nonlinear hardening
// the local Newton solve is differentiated by one AD Newton step at the
// converged root (implicit function theorem).
//
// With yield_stress = +inf it is the Hencky hyperelastic solid ("elastic").
#include <limits>
#include <memory>

#include "fem/material/hardening.h"
#include "fem/material/material.h"

namespace greenbody::fem {

class J2Hencky final : public Material {
 public:
  // hardening == nullptr: purely elastic (Hencky).
  J2Hencky(double youngs_modulus, double poisson_ratio, std::shared_ptr<const Hardening> hardening);

  bool update(const AxiF& F, const History& old, History& updated, Response& out,
              UpdateMode mode = UpdateMode::automatic) const override;
  std::string name() const override { return hardening_ ? "j2" : "elastic"; }
  double shear_modulus() const override { return G_; }
  double bulk_modulus() const override { return K_; }

 private:
  double G_, K_;
  std::shared_ptr<const Hardening> hardening_;
};

}  // namespace greenbody::fem
