#pragma once
// Logarithmic-strain kinematics shared by the multiplicative (F = Fe Fp)
// elastoplastic models with Hencky elasticity and exponential-map return
// (Simo 1992; de Souza Neto, Peric & Owen 2008, ch. 14):
//   b_e^trial = F C_p^{-1}_n F^T,   eps^trial = 1/2 ln b_e^trial,
//   b_e^{n+1} = exp(2 eps_e),      C_p^{-1}_{n+1} = F^{-1} b_e^{n+1} F^{-T}.
// Axisymmetric block structure: the r-z block logarithm/exponential are closed
// form (ln A = alpha 1 + beta A, alpha and beta smooth in the invariants, a
// series near equal eigenvalues), the hoop direction is principal. Templated
// on the scalar so the same code runs on doubles and on fem/material/dual.h.
#include <array>
#include <cmath>

#include "fem/material/dual.h"
#include "fem/material/material.h"

namespace greenbody::fem::logstrain {

// g(q) = atanh(sqrt q)/sqrt q, smooth in q in [0, 1).
template <typename T>
T atanh_ratio(const T& q) {
  using std::atanh;
  using std::sqrt;
  if (value_of(q) < 1e-4) {
    // 1 + q/3 + q^2/5 + q^3/7 + q^4/9; truncation error < q^5/11 < 1e-20.
    return 1.0 + q * (1.0 / 3.0 + q * (1.0 / 5.0 + q * (1.0 / 7.0 + q / 9.0)));
  }
  const T s = sqrt(q);
  return atanh(s) / s;
}

// Symmetric 2x2 block (a11, a12, a22) of an SPD matrix: returns ln A.
template <typename T>
void log_sym2(const T& a11, const T& a12, const T& a22, T& l11, T& l12, T& l22) {
  using std::log;
  const T m = 0.5 * (a11 + a22);
  const T h = 0.5 * (a11 - a22);
  const T q = (h * h + a12 * a12) / (m * m);  // (delta/m)^2 < 1 for SPD
  const T g = atanh_ratio(q);
  const T beta = g / m;
  const T alpha = 0.5 * log(m * m * (1.0 - q)) - g;
  l11 = alpha + beta * a11;
  l12 = beta * a12;
  l22 = alpha + beta * a22;
}

// exp of a symmetric 2x2 block (double only: history update).
inline void exp_sym2(double a11, double a12, double a22, double& e11, double& e12, double& e22) {
  const double m = 0.5 * (a11 + a22);
  const double h = 0.5 * (a11 - a22);
  const double d2 = h * h + a12 * a12;
  const double d = std::sqrt(d2);
  const double c = std::cosh(d);
  const double s = d2 < 1e-8 ? 1.0 + d2 / 6.0 + d2 * d2 / 120.0 : std::sinh(d) / d;
  const double em = std::exp(m);
  e11 = em * (c + s * h);
  e22 = em * (c - s * h);
  e12 = em * s * a12;
}

// Components (11, 12, 22, 33) of a symmetric axisymmetric tensor.
template <typename T>
using Sym = std::array<T, 4>;

// eps^trial = 1/2 ln(F C_p^{-1} F^T) on the block and the hoop direction.
template <typename T>
Sym<T> trial_strain(const T (&F)[5], const std::array<double, 4>& cp_inv) {
  using std::log;
  const double c11 = cp_inv[0], c12 = cp_inv[1], c22 = cp_inv[2], c33 = cp_inv[3];
  const T FC11 = F[Frr] * c11 + F[Frz] * c12, FC12 = F[Frr] * c12 + F[Frz] * c22;
  const T FC21 = F[Fzr] * c11 + F[Fzz] * c12, FC22 = F[Fzr] * c12 + F[Fzz] * c22;
  const T b11 = FC11 * F[Frr] + FC12 * F[Frz];
  const T b12 = FC11 * F[Fzr] + FC12 * F[Fzz];
  const T b22 = FC21 * F[Fzr] + FC22 * F[Fzz];
  const T b33 = F[Ftt] * F[Ftt] * c33;
  T e11, e12, e22;
  log_sym2(b11, b12, b22, e11, e12, e22);
  return {{0.5 * e11, 0.5 * e12, 0.5 * e22, 0.5 * log(b33)}};
}

// C_p^{-1}_{n+1} = F^{-1} exp(2 eps_e) F^{-T} (F with det of the block > 0).
inline std::array<double, 4> plastic_metric(const AxiF& F, const Sym<double>& eps_e) {
  double be11, be12, be22;
  exp_sym2(2.0 * eps_e[0], 2.0 * eps_e[1], 2.0 * eps_e[2], be11, be12, be22);
  const double be33 = std::exp(2.0 * eps_e[3]);
  const double det2 = F[Frr] * F[Fzz] - F[Frz] * F[Fzr];
  const double i11 = F[Fzz] / det2, i12 = -F[Frz] / det2, i21 = -F[Fzr] / det2, i22 = F[Frr] / det2;
  const double A11 = i11 * be11 + i12 * be12, A12 = i11 * be12 + i12 * be22;
  const double A21 = i21 * be11 + i22 * be12, A22 = i21 * be12 + i22 * be22;
  return {{A11 * i11 + A12 * i12, A11 * i21 + A12 * i22, A21 * i21 + A22 * i22, be33 / (F[Ftt] * F[Ftt])}};
}

// Stores the Kirchhoff stress (tau_rr, tau_rz, tau_zz, tau_tt, as AD numbers in
// the five components of F) and its derivative d tau / d F in the response;
// false if a component is not finite (the caller then rejects the update).
inline bool store_kirchhoff_stress(const Dual<5>& t11, const Dual<5>& t12, const Dual<5>& t22, const Dual<5>& t33,
                                   Response& out) {
  const Dual<5>* t[4] = {&t11, &t12, &t22, &t33};
  for (int a = 0; a < 4; ++a) {
    out.tau[a] = t[a]->v;
    for (int b = 0; b < 5; ++b) out.dtau_dF[a][b] = t[a]->d[b];
    if (!std::isfinite(out.tau[a])) return false;
  }
  return true;
}

// The Kirchhoff stress of an isotropic model whose return map scales the trial
// deviator: tau = tau_m 1 + 2 G f dev(eps_tr) (f = 1 when elastic; J2 radial
// return, Deshpande-Fleck's deviatoric factor), stored as above. `two_G_f` is
// 2 G f; d11..d33 are the components of dev(eps_tr) (d12 its shear).
inline bool store_scaled_deviator_stress(const Dual<5>& tau_m, const Dual<5>& two_G_f, const Dual<5>& d11,
                                         const Dual<5>& d12, const Dual<5>& d22, const Dual<5>& d33, Response& out) {
  return store_kirchhoff_stress(tau_m + two_G_f * d11, two_G_f * d12, tau_m + two_G_f * d22, tau_m + two_G_f * d33,
                                out);
}

}  // namespace greenbody::fem::logstrain
