#pragma once
// Constitutive interface of the axisymmetric solver.
//
// Axisymmetric kinematics without torsion: the deformation gradient has the
// block form  F = [[F_rr, F_rz, 0], [F_zr, F_zz, 0], [0, 0, F_tt]]  with the
// hoop stretch F_tt = 1 + u_r / r. It is passed as the 5-vector
//   AxiF = {F_rr, F_rz, F_zr, F_zz, F_tt}      (F_rz = d u_r / d Z).
// Kirchhoff stress tau = J sigma is symmetric with the same block structure:
//   AxiTau = {tau_rr, tau_rz, tau_zz, tau_tt}.
//
// A material returns tau and its exact (algorithmic) derivative with respect to
// F, dtau_dF[a][b] = d tau_a / d F_b, from which the solver forms the first
// Piola stress P = tau F^{-T} and its tangent dP/dF (total Lagrangian). The
// spatial tangent in the usual sense follows as c_ijkl = (d tau_ij / d F_km) F_lm;
// dtau_dF is the more convenient carrier on the 5-component block.
#include <array>
#include <memory>
#include <string>

namespace greenbody::fem {

using AxiF = std::array<double, 5>;
using AxiTau = std::array<double, 4>;
using AxiTangent = std::array<std::array<double, 5>, 4>;

enum AxiFIndex { Frr = 0, Frz = 1, Fzr = 2, Fzz = 3, Ftt = 4 };
enum AxiTauIndex { Trr = 0, Trz = 1, Tzz = 2, Ttt = 3 };

inline AxiF identity_F() { return {{1.0, 0.0, 0.0, 1.0, 1.0}}; }

// Quadrature-point history. Generic enough for J2 and a later pressure-
// dependent model: plastic metric, a scalar hardening variable, a spare
// internal variable (e.g. plastic volumetric strain of a porous model) and the
// accumulated plastic dissipation per unit reference volume.
struct History {
  // C_p^{-1} on the r-z block (11, 12, 22) and hoop (33).
  std::array<double, 4> cp_inv{{1.0, 0.0, 1.0, 1.0}};
  double eps_p = 0.0;        // equivalent plastic strain
  double internal = 0.0;     // spare internal variable for other models
  double dissipation = 0.0;  // J/m^3 (reference volume)
};

struct Response {
  AxiTau tau{};
  AxiTangent dtau_dF{};
  bool plastic = false;
};

// automatic: elastic or plastic by the trial yield function. keep_plastic:
// the solver holds a point that alternates between elastic and plastic within
// one load step on the yield surface (plastic corrector also for a slightly
// negative trial yield function, i.e. a tiny negative increment), which
// removes the two-cycle of Newton at a kink of the return map.
enum class UpdateMode { automatic, keep_plastic };

class Material {
 public:
  virtual ~Material() = default;
  // Computes the stress at F from the converged history `old` of the last
  // step; writes the updated history to `updated`. Returns false when the
  // constitutive update fails (return map not converged, J <= 0, ...); the
  // solver then cuts the load step back.
  virtual bool update(const AxiF& F, const History& old, History& updated, Response& out,
                      UpdateMode mode = UpdateMode::automatic) const = 0;
  virtual std::string name() const = 0;
  // Small-strain shear and bulk moduli (penalty scaling, diagnostics).
  virtual double shear_modulus() const = 0;
  virtual double bulk_modulus() const = 0;
  // true: geometrically linear model; the solver uses P = tau (= sigma) and
  // the reference configuration throughout (used to verify the discretisation
  // against small-strain theory such as Hertz).
  virtual bool small_strain() const { return false; }
};

}  // namespace greenbody::fem
