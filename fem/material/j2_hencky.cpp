#include "fem/material/j2_hencky.h"

#include <cmath>

#include "common/errors.h"
#include "fem/material/dual.h"
#include "fem/material/log_strain.h"

namespace greenbody::fem {

namespace {

using D = Dual<5>;

// Local Newton for q_tr - 3 G dg - sigma_y(ep + dg) = 0 on [0, q_tr / 3G],
// safeguarded by bisection. Returns false if not converged.
bool solve_return(const Hardening& hard, double G, double q_tr, double ep, double& dg) {
  double lo = 0.0, hi = q_tr / (3.0 * G);
  dg = 0.0;
  const double scale = q_tr;
  for (int it = 0; it < 60; ++it) {
    const double f = q_tr - 3.0 * G * dg - hard.yield_stress(ep + dg);
    if (!std::isfinite(f)) return false;
    if (std::abs(f) <= 1e-13 * scale) return true;
    if (f > 0) lo = dg; else hi = dg;
    const double df = -3.0 * G - hard.slope(ep + dg);
    double next = dg - f / df;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    dg = next;
    if (hi - lo <= 1e-16 * (hi + 1e-300)) return true;
  }
  return false;
}

}  // namespace

J2Hencky::J2Hencky(double E, double nu, std::shared_ptr<const Hardening> hardening)
    : G_(E / (2.0 * (1.0 + nu))), K_(E / (3.0 * (1.0 - 2.0 * nu))), hardening_(std::move(hardening)) {
  if (!(E > 0.0)) throw io::InputError("material.youngs_modulus_Pa must be > 0");
  if (!(nu > -1.0 && nu < 0.5)) throw io::InputError("material.poisson_ratio must be in (-1, 0.5)");
}

bool J2Hencky::update(const AxiF& Fv, const History& old, History& updated, Response& out,
                      UpdateMode mode) const {
  D F[5];
  for (int i = 0; i < 5; ++i) F[i] = D::variable(Fv[i], i);
  const double det2 = Fv[Frr] * Fv[Fzz] - Fv[Frz] * Fv[Fzr];
  if (!(det2 > 0.0) || !(Fv[Ftt] > 0.0) || !std::isfinite(det2)) return false;

  // eps^trial = 1/2 ln(F C_p^{-1}_n F^T).
  const logstrain::Sym<D> e = logstrain::trial_strain(F, old.cp_inv);
  const D e11 = e[0], e12 = e[1], e22 = e[2], e33 = e[3];

  const D tr = e11 + e22 + e33;
  const D d11 = e11 - tr / 3.0, d22 = e22 - tr / 3.0, d33 = e33 - tr / 3.0;
  D factor(1.0);  // dev eps_e = factor * dev eps_trial
  double eps_p_new = old.eps_p, dissipation = old.dissipation;
  bool plastic = false;

  if (hardening_) {
    const D dev2 = d11 * d11 + d22 * d22 + d33 * d33 + 2.0 * e12 * e12;
    const double q_tr = 2.0 * G_ * std::sqrt(1.5 * dev2.v);
    const double sy = hardening_->yield_stress(old.eps_p);
    bool do_plastic = q_tr - sy > 1e-12 * sy;
    double dg = 0.0;
    if (do_plastic) {
      if (!solve_return(*hardening_, G_, q_tr, old.eps_p, dg)) return false;
    } else if (mode == UpdateMode::keep_plastic && q_tr > 0.9 * sy) {
      // held plastic just below the yield surface: small negative dgamma;
      // released (elastic) if that is not small
      for (int it = 0; it < 20; ++it) {
        const double f = q_tr - 3.0 * G_ * dg - hardening_->yield_stress(old.eps_p + dg);
        dg += f / (3.0 * G_ + hardening_->slope(old.eps_p + dg));
        if (std::abs(f) <= 1e-13 * sy) break;
      }
      do_plastic = std::isfinite(dg) && old.eps_p + dg >= 0.0;
      if (!do_plastic) dg = 0.0;
    }
    if (do_plastic) {
      plastic = true;
      const D q_tr_d = 2.0 * G_ * sqrt(1.5 * dev2);
      const double H = hardening_->slope(old.eps_p + dg);
      const double f = q_tr - 3.0 * G_ * dg - hardening_->yield_stress(old.eps_p + dg);
      // one Newton step in AD carries d(dgamma)/dF exactly
      const D dg_d = dg + (q_tr_d - q_tr + f) / (3.0 * G_ + H);
      factor = 1.0 - 3.0 * G_ * dg_d / q_tr_d;
      eps_p_new = old.eps_p + dg;
      dissipation += hardening_->yield_stress(eps_p_new) * std::max(dg, 0.0);
    }
  }

  if (!logstrain::store_scaled_deviator_stress(K_ * tr, 2.0 * G_ * factor, d11, e12, d22, d33, out)) return false;
  out.plastic = plastic;

  // History: b_e = exp(2 eps_e), C_p^{-1} = F^{-1} b_e F^{-T}.
  updated = old;
  updated.eps_p = eps_p_new;
  updated.dissipation = dissipation;
  if (plastic) {
    const double f = factor.v, trv = tr.v;
    const double ee11 = trv / 3.0 + f * d11.v, ee22 = trv / 3.0 + f * d22.v;
    const double ee33 = trv / 3.0 + f * d33.v, ee12 = f * e12.v;
    updated.cp_inv = logstrain::plastic_metric(Fv, {{ee11, ee12, ee22, ee33}});
  }
  return true;
}

}  // namespace greenbody::fem
