#include "fem/material/deshpande_fleck.h"

#include <cmath>
#include <limits>

#include "common/errors.h"
#include "fem/material/dual.h"
#include "fem/material/log_strain.h"

namespace greenbody::fem {

namespace {

using D = Dual<5>;

// The scalar return problem at fixed trial state, in the multiplier
// x = dgamma / sigma_hat (see deshpande_fleck.h). Squared von Mises stress
// instead of sigma_e keeps it smooth at sigma_e = 0 (hydrostatic loading).
struct ReturnProblem {
  double se2_tr, sm_tr;  // sigma_e^2, sigma_m of the trial state
  double a2, beta;       // alpha^2, 1 + (alpha/3)^2
  double c1, c2;         // 3 G / beta, K alpha^2 / beta
  double ep_n;           // eps_hat_p at the start of the step
  const Hardening* hard;

  struct Eval {
    double S, g, dg;  // sigma_hat(x), g(x), g'(x)
  };
  Eval eval(double x) const {
    const double ue = 1.0 + c1 * x, um = 1.0 + c2 * x;
    const double se2 = se2_tr / (ue * ue), sm = sm_tr / um;
    const double S = std::sqrt((se2 + a2 * sm * sm) / beta);
    const double dS = (-c1 * se2 / ue - a2 * c2 * sm * sm / um) / (beta * S);
    const double ep = ep_n + x * S;
    return {S, S - hard->yield_stress(ep), dS - hard->slope(ep) * (S + x * dS)};
  }
};

// g(x) = 0 on x >= 0 by Newton safeguarded with bisection on a bracket found
// by doubling (g(0) > 0, g -> -Y < 0 as x -> inf). false if not converged.
bool solve_return(const ReturnProblem& rp, double scale, double& x) {
  double lo = 0.0, hi = 1.0 / rp.c1;
  for (int k = 0; rp.eval(hi).g > 0.0; ++k) {
    if (k > 200) return false;
    lo = hi;
    hi *= 2.0;
  }
  x = lo;
  for (int it = 0; it < 100; ++it) {
    const auto e = rp.eval(x);
    if (!std::isfinite(e.g)) return false;
    if (std::abs(e.g) <= 1e-13 * scale) return true;
    if (e.g > 0) lo = x; else hi = x;
    double next = x - e.g / e.dg;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    x = next;
    if (hi - lo <= 1e-16 * hi) return true;
  }
  return false;
}

}  // namespace

DeshpandeFleck::DeshpandeFleck(double E, double nu, double alpha, double D0, std::shared_ptr<const Hardening> h)
    : G_(E / (2.0 * (1.0 + nu))), K_(E / (3.0 * (1.0 - 2.0 * nu))), alpha_(alpha), D0_(D0),
      hardening_(std::move(h)) {
  if (!(E > 0.0)) throw io::InputError("material.youngs_modulus_Pa must be > 0");
  if (!(nu > -1.0 && nu < 0.5)) throw io::InputError("material.poisson_ratio must be in (-1, 0.5)");
  if (!(alpha >= 0.0 && std::isfinite(alpha))) throw io::InputError("material.yield_surface_alpha must be >= 0");
  if (!(D0 > 0.0 && D0 <= 1.0)) throw io::InputError("material.initial_relative_density must be in (0, 1]");
  if (!hardening_) throw io::InputError("material.hardening: the deshpande_fleck model needs a hardening law");
}

double DeshpandeFleck::relative_density(const History& h) const {
  return D0_ * std::exp(-plastic_volumetric_strain(h));
}

bool DeshpandeFleck::update(const AxiF& Fv, const History& old, History& updated, Response& out,
                            UpdateMode mode) const {
  const double det2 = Fv[Frr] * Fv[Fzz] - Fv[Frz] * Fv[Fzr];
  if (!(det2 > 0.0) || !(Fv[Ftt] > 0.0) || !std::isfinite(det2)) return false;
  D F[5];
  for (int i = 0; i < 5; ++i) F[i] = D::variable(Fv[i], i);
  const logstrain::Sym<D> e = logstrain::trial_strain(F, old.cp_inv);

  const D tr = e[0] + e[2] + e[3];
  const D d11 = e[0] - tr / 3.0, d22 = e[2] - tr / 3.0, d33 = e[3] - tr / 3.0, d12 = e[1];
  const D dev2 = d11 * d11 + d22 * d22 + d33 * d33 + 2.0 * d12 * d12;
  const D se2_tr = 6.0 * G_ * G_ * dev2;  // sigma_e^2 = 3/2 |2 G dev eps|^2
  const D sm_tr = K_ * tr;

  const double a2 = alpha_ * alpha_, beta = 1.0 + a2 / 9.0;
  const ReturnProblem rp{se2_tr.v, sm_tr.v, a2, beta, 3.0 * G_ / beta, K_ * a2 / beta, old.eps_p, hardening_.get()};
  const double S_tr = std::sqrt((se2_tr.v + a2 * sm_tr.v * sm_tr.v) / beta);
  const double Y_n = hardening_->yield_stress(old.eps_p);

  bool plastic = S_tr - Y_n > 1e-12 * Y_n;
  double x = 0.0;
  if (plastic) {
    if (!solve_return(rp, Y_n, x)) return false;
  } else if (mode == UpdateMode::keep_plastic && S_tr > 0.9 * Y_n) {
    // held plastic just below the yield surface (see UpdateMode): plain Newton
    // from x = 0 to a small negative multiplier; released if that is not small
    for (int it = 0; it < 20; ++it) {
      const auto ev = rp.eval(x);
      if (std::abs(ev.g) <= 1e-13 * Y_n) break;
      x -= ev.g / ev.dg;
    }
    const auto ev = rp.eval(x);
    plastic = std::isfinite(x) && std::abs(ev.g) <= 1e-10 * Y_n && 1.0 + rp.c1 * x > 0.5 &&
              1.0 + rp.c2 * x > 0.5 && old.eps_p + x * ev.S >= 0.0;
    if (!plastic) x = 0.0;
  }

  // Corrected state; in AD, x carries d x / d F by one Newton step at the
  // root (implicit function theorem) when plastic.
  D xd(x);
  double S = S_tr;
  if (plastic) {
    const auto ev = rp.eval(x);
    S = ev.S;
    const D Sd = sqrt((se2_tr / ((1.0 + rp.c1 * x) * (1.0 + rp.c1 * x)) +
                       a2 * (sm_tr / (1.0 + rp.c2 * x)) * (sm_tr / (1.0 + rp.c2 * x))) / beta);
    const double ep = old.eps_p + x * S;
    const D gd = Sd - (hardening_->yield_stress(ep) + hardening_->slope(ep) * x * (Sd - S));
    xd = x - gd / ev.dg;
  }
  const D dev_factor = 1.0 / (1.0 + rp.c1 * xd);  // s = dev_factor s_tr
  const D sm = sm_tr / (1.0 + rp.c2 * xd);
  if (!logstrain::store_scaled_deviator_stress(sm, 2.0 * G_ * dev_factor, d11, d12, d22, d33, out)) return false;
  out.plastic = plastic;

  updated = old;
  if (plastic) {
    const double dgamma = x * S;  // = d eps_hat_p (work conjugate: tau : d eps_p = sigma_hat dgamma)
    updated.eps_p = old.eps_p + dgamma;
    updated.dissipation = old.dissipation + hardening_->yield_stress(updated.eps_p) * std::max(dgamma, 0.0);
    // eps_e = dev_factor dev eps_tr + sigma_m / (3K) 1; ln J_p grows by the
    // plastic part of the trace, so that ln J = ln J_e + ln J_p exactly.
    const double f = dev_factor.v, ev3 = sm.v / (3.0 * K_);
    const logstrain::Sym<double> eps_e{{f * d11.v + ev3, f * d12.v, f * d22.v + ev3, f * d33.v + ev3}};
    updated.internal = old.internal + (tr.v - sm.v / K_);
    updated.cp_inv = logstrain::plastic_metric(Fv, eps_e);
  }
  return true;
}

}  // namespace greenbody::fem
