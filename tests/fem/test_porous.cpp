// Issue 4, part 2: the porous granule model (finite-strain Deshpande-Fleck,
// fem/material/deshpande_fleck.h) against its analytical homogeneous
// responses, its consistent tangent, objectivity, and the J2 limit alpha -> 0.
//
// Analytical responses. In hydrostatic and in uniaxial (laterally stress-free)
// compression the stress path is proportional, so the flow direction
// d eps_p / d eps_hat_p is constant and the rate equations of the model
// integrate by hand in logarithmic strain (beta = 1 + (alpha/3)^2):
//   hydrostatic, F = lambda 1:  sigma_m = -sqrt(beta) Y / alpha,
//     eps_v_p = -(alpha / sqrt(beta)) eps_hat,
//     3 ln lambda = eps_v_p + sigma_m / K;
//   uniaxial, F = diag(l_r, l_z, l_r):  tau_zz = -Y, sigma_hat = |tau_zz|,
//     ln l_z = -eps_hat - Y / E,
//     ln l_r = nu_p eps_hat + nu Y / E,  nu_p = (1/2 - (alpha/3)^2) / beta;
// with Y = Y(eps_hat) solved for eps_hat by bisection below (the "quadrature"
// of the 1-D ODE is exact here). The model is driven through many small steps
// with the history carried over (C_p^{-1}, eps_hat, ln J_p), so the test also
// checks the exponential-map history update. The issue asks for 0.5 %; the
// discrete algorithm is exact on proportional paths, so we assert 1e-7, which
// a wrong flow direction, normalisation or history term fails by far.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include "fem/material/deshpande_fleck.h"
#include "fem/material/hardening.h"
#include "fem/material/j2_hencky.h"
#include "fem/parameters.h"
#include "fem/solver.h"
#include "cylinder_fixture.h"

using namespace greenbody::fem;

namespace {

const double E = 1e9, nu = 0.3, Y0 = 5e6, D0 = 0.48;
const double K = E / (3 * (1 - 2 * nu));

std::shared_ptr<const Hardening> hardening(const std::string& kind) {
  if (kind == "linear") return std::make_shared<LinearHardening>(Y0, 0.05 * E);
  if (kind == "perfect") return std::make_shared<LinearHardening>(Y0, 0.0);
  if (kind == "power") return std::make_shared<PowerHardening>(Y0, 0.002, 4.0);
  return std::make_shared<TableHardening>(std::vector<double>{0.0, 0.05, 0.2, 1.0},
                                          std::vector<double>{Y0, 1.5 * Y0, 2.0 * Y0, 2.2 * Y0});
}

DeshpandeFleck porous(double alpha, const std::string& kind = "power") {
  return DeshpandeFleck(E, nu, alpha, D0, hardening(kind));
}

// Root of an increasing function on [lo, hi] by bisection (to round-off).
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::abs(hi); ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

AxiF deformation(double s) {
  return {{1.0 + 0.03 * s, 0.05 * s, -0.02 * s, 1.0 - 0.12 * s, 1.0 + 0.04 * s}};
}

// Relative error of the algorithmic tangent against central differences.
double tangent_fd_error(const Material& m, const AxiF& F, const History& old, bool expect_plastic,
                        UpdateMode mode = UpdateMode::automatic) {
  History upd;
  Response r0;
  EXPECT_TRUE(m.update(F, old, upd, r0, mode));
  EXPECT_EQ(r0.plastic, expect_plastic);
  double err = 0.0, scale = 0.0;
  const double d = 1e-6;  // truncation ~ d^2, round-off ~ 1e-16 / d
  for (int b = 0; b < 5; ++b) {
    AxiF Fp = F, Fm = F;
    Fp[b] += d;
    Fm[b] -= d;
    Response rp, rm;
    EXPECT_TRUE(m.update(Fp, old, upd, rp, mode));
    EXPECT_TRUE(m.update(Fm, old, upd, rm, mode));
    for (int a = 0; a < 4; ++a) {
      err = std::max(err, std::abs((rp.tau[a] - rm.tau[a]) / (2 * d) - r0.dtau_dF[a][b]));
      scale = std::max(scale, std::abs(r0.dtau_dF[a][b]));
    }
  }
  return err / scale;
}

History after(const Material& m, const AxiF& F, const History& h0 = History()) {
  History h1;
  Response r;
  EXPECT_TRUE(m.update(F, h0, h1, r));
  return h1;
}

// Delegates to the porous model and records the range of the relative
// density over the converged histories it is handed (History `old` of every
// call is an accepted state), so a solver test can see the density field.
class DensityRecorder final : public Material {
 public:
  explicit DensityRecorder(std::shared_ptr<const DeshpandeFleck> m) : m_(std::move(m)) {}
  bool update(const AxiF& F, const History& old, History& updated, Response& out,
              UpdateMode mode) const override {
    const double D = m_->relative_density(old);
    D_min = std::min(D_min, D);
    D_max = std::max(D_max, D);
    return m_->update(F, old, updated, out, mode);
  }
  std::string name() const override { return m_->name(); }
  double shear_modulus() const override { return m_->shear_modulus(); }
  double bulk_modulus() const override { return m_->bulk_modulus(); }
  mutable double D_min = 1e300, D_max = 0.0;

 private:
  std::shared_ptr<const DeshpandeFleck> m_;
};

double det_cp_inv(const History& h) { return (h.cp_inv[0] * h.cp_inv[2] - h.cp_inv[1] * h.cp_inv[1]) * h.cp_inv[3]; }

}  // namespace

TEST(Porous, HydrostaticCompressionMatchesAnalytical) {
  for (double alpha : {0.5, 1.5, 3.0}) {
    const auto m = porous(alpha);
    const auto Y = hardening("power");
    const double sb = std::sqrt(1 + alpha * alpha / 9);
    History h;
    double worst = 0;
    const int n = 40;
    for (int i = 1; i <= n; ++i) {
      const double lam = 1.0 - 0.2 * i / n;  // J down to 0.512
      History next;
      Response r;
      ASSERT_TRUE(m.update(AxiF{{lam, 0, 0, lam, lam}}, h, next, r));
      h = next;
      const double ln3 = 3 * std::log(lam);
      double ep = 0.0, sm = K * ln3;
      if (-sm > sb * Y0 / alpha) {  // yielded
        ep = bisect([&](double e) { return alpha / sb * e + ln3 + sb * Y->yield_stress(e) / (alpha * K); }, 0.0, 10.0);
        sm = -sb * Y->yield_stress(ep) / alpha;
      }
      const double ev = -alpha / sb * ep;
      const double err = std::max({std::abs(r.tau[Trr] / sm - 1), std::abs(r.tau[Tzz] / sm - 1),
                                   std::abs(r.tau[Ttt] / sm - 1), std::abs(r.tau[Trz] / sm),
                                   std::abs(h.eps_p - ep) / std::max(ep, 1e-3),
                                   std::abs(m.relative_density(h) / (D0 * std::exp(-ev)) - 1),
                                   // J_p^-2 = det C_p^-1: ln J_p tracked consistently with C_p
                                   std::abs(-0.5 * std::log(det_cp_inv(h)) - h.internal)});
      worst = std::max(worst, err);
      if (i == n)
        std::printf("  alpha %.1f: J %.3f  sigma_m %.5e Pa (analytical %.5e)  D %.5f (analytical %.5f)\n", alpha,
                    lam * lam * lam, r.tau[Trr], sm, m.relative_density(h), D0 * std::exp(-ev));
    }
    std::printf("  alpha %.1f: max rel. error over the path %.2e\n", alpha, worst);
    EXPECT_LT(worst, 1e-7) << alpha;
    EXPECT_GT(m.relative_density(h), D0 * 1.2);  // it did densify substantially
  }
}

TEST(Porous, UniaxialCompressionMatchesAnalyticalWithLateralStrain) {
  // alpha = 2.5 gives nu_p < 0: the granule contracts laterally while crushed.
  for (double alpha : {0.5, 1.5, 2.5}) {
    const auto m = porous(alpha, "linear");
    const auto Y = hardening("linear");
    const double beta = 1 + alpha * alpha / 9, nu_p = (0.5 - alpha * alpha / 9) / beta;
    History h;
    double worst = 0, lr = 1.0;
    const int n = 40;
    for (int i = 1; i <= n; ++i) {
      const double lz = 1.0 - 0.4 * i / n;
      History next;
      Response r;
      // lateral stretch for tau_rr = tau_tt = 0 (tau_rr increases with l_r)
      lr = bisect(
          [&](double l) {
            EXPECT_TRUE(m.update(AxiF{{l, 0, 0, lz, l}}, h, next, r));
            return r.tau[Trr];
          },
          0.7, 1.5);
      ASSERT_TRUE(m.update(AxiF{{lr, 0, 0, lz, lr}}, h, next, r));
      h = next;
      const double ez = -std::log(lz);
      double ep = 0.0, tau = E * ez;
      if (tau > Y0) {
        ep = bisect([&](double e) { return e + Y->yield_stress(e) / E - ez; }, 0.0, 10.0);
        tau = Y->yield_stress(ep);
      }
      const double er = nu_p * ep + nu * tau / E;
      const double ev = (2 * nu_p - 1) * ep;
      const double err = std::max({std::abs(-r.tau[Tzz] / tau - 1), std::abs(r.tau[Ttt]) / tau,
                                   std::abs(std::log(lr) / er - 1), std::abs(h.eps_p - ep) / std::max(ep, 1e-3),
                                   std::abs(m.relative_density(h) / (D0 * std::exp(-ev)) - 1)});
      worst = std::max(worst, err);
      if (i == n)
        std::printf("  alpha %.1f: l_z %.2f  tau_zz %.5e Pa (analytical %.5e)  lateral ratio -ln l_r/ln l_z %.5f "
                    "(analytical %.5f, nu_p %.4f)  D %.4f\n",
                    alpha, lz, r.tau[Tzz], -tau, -std::log(lr) / std::log(lz), er / ez, nu_p,
                    m.relative_density(h));
    }
    std::printf("  alpha %.1f: max rel. error over the path %.2e\n", alpha, worst);
    EXPECT_LT(worst, 1e-7) << alpha;
  }
}

TEST(Porous, TangentMatchesFiniteDifference) {
  // Same requirement as J2 (issue 3): relative error < 1e-5.
  for (const std::string kind : {"linear", "perfect", "power", "table"}) {
    for (double alpha : {0.0, 1.5, 3.0}) {
      const auto m = porous(alpha, kind);
      const History h = after(m, deformation(0.6));
      const double e1 = tangent_fd_error(m, deformation(1.0), h, true);
      // hydrostatic plastic state: sigma_e = 0, the return acts on sigma_m only
      const double e2 = alpha > 0 ? tangent_fd_error(m, AxiF{{0.9, 0, 0, 0.9, 0.9}}, History(), true) : 0.0;
      // elastic unloading from the plastic state
      const double e3 = tangent_fd_error(m, deformation(0.55), h, false);
      std::printf("  %-7s alpha %.1f: tangent FD rel. error plastic %.2e, hydrostatic %.2e, elastic %.2e\n",
                  kind.c_str(), alpha, e1, e2, e3);
      EXPECT_LT(e1, 1e-5);
      EXPECT_LT(e2, 1e-5);
      EXPECT_LT(e3, 1e-5);
    }
  }
  // elastic at F = 1 (equal eigenvalues: series branch of ln)
  EXPECT_LT(tangent_fd_error(porous(1.5), identity_F(), History(), false), 1e-5);
}

TEST(Porous, HeldPlasticJustInsideTheSurface) {
  // UpdateMode::keep_plastic (used by the solver against a two-cycle of
  // Newton at the elastic/plastic kink): a slight elastic unloading from a
  // plastic state stays on the yield surface with a small negative
  // increment of eps_hat_p, and its tangent is still exact.
  const auto m = porous(1.5);
  const History h = after(m, deformation(1.0));
  History held;
  Response r;
  ASSERT_TRUE(m.update(deformation(0.999), h, held, r, UpdateMode::keep_plastic));
  ASSERT_TRUE(r.plastic);
  EXPECT_LT(held.eps_p, h.eps_p);
  EXPECT_GT(held.eps_p, h.eps_p - 1e-3);
  const double err = tangent_fd_error(m, deformation(0.999), h, true, UpdateMode::keep_plastic);
  std::printf("  held plastic: d eps_hat_p %.2e, tangent FD rel. error %.2e\n", held.eps_p - h.eps_p, err);
  EXPECT_LT(err, 1e-5);
  ASSERT_TRUE(m.update(deformation(0.999), h, held, r));  // automatic: elastic
  EXPECT_FALSE(r.plastic);
}

TEST(Porous, ObjectiveUnderRigidRotation) {
  // tau(Q F) = Q tau(F) Q^T, same internal variables; round-off tolerance.
  const auto m = porous(1.5);
  const History h = after(m, deformation(0.6));
  const AxiF F = deformation(1.0);
  History u1, u2;
  Response r, rq;
  ASSERT_TRUE(m.update(F, h, u1, r));
  ASSERT_TRUE(r.plastic);
  for (double th : {0.3, 1.2, -2.5}) {
    const double c = std::cos(th), s = std::sin(th);
    const AxiF QF = {{c * F[Frr] - s * F[Fzr], c * F[Frz] - s * F[Fzz], s * F[Frr] + c * F[Fzr],
                     s * F[Frz] + c * F[Fzz], F[Ftt]}};
    ASSERT_TRUE(m.update(QF, h, u2, rq));
    const double t11 = r.tau[Trr], t12 = r.tau[Trz], t22 = r.tau[Tzz];
    const double scale = std::abs(t11) + std::abs(t22) + std::abs(r.tau[Ttt]);
    EXPECT_NEAR(rq.tau[Trr], c * c * t11 - 2 * c * s * t12 + s * s * t22, 1e-10 * scale);
    EXPECT_NEAR(rq.tau[Tzz], s * s * t11 + 2 * c * s * t12 + c * c * t22, 1e-10 * scale);
    EXPECT_NEAR(rq.tau[Trz], c * s * (t11 - t22) + (c * c - s * s) * t12, 1e-10 * scale);
    EXPECT_NEAR(rq.tau[Ttt], r.tau[Ttt], 1e-10 * scale);
    EXPECT_NEAR(u2.eps_p, u1.eps_p, 1e-12);
    EXPECT_NEAR(u2.internal, u1.internal, 1e-12);
  }
}

TEST(Porous, AlphaZeroIsJ2) {
  // alpha = 0: the Deshpande-Fleck surface is von Mises and the flow is
  // isochoric, so stress, tangent and history equal J2 with the same Y along a
  // multi-step non-proportional path, to round-off (1e-10 relative).
  for (const std::string kind : {"linear", "power", "table"}) {
    const auto df = porous(0.0, kind);
    const J2Hencky j2(E, nu, hardening(kind));
    History hd, hj;
    double worst = 0;
    for (int i = 1; i <= 10; ++i) {
      const double s = i <= 7 ? 0.2 * i : 1.4 - 0.05 * (i - 7);  // load, then partly unload
      AxiF F = deformation(s);
      F[Ftt] += 0.01 * std::sin(i);  // non-proportional
      History nd, nj;
      Response rd, rj;
      ASSERT_TRUE(df.update(F, hd, nd, rd));
      ASSERT_TRUE(j2.update(F, hj, nj, rj));
      EXPECT_EQ(rd.plastic, rj.plastic);
      double ts = 0, ks = 0;
      for (int a = 0; a < 4; ++a) {
        ts = std::max(ts, std::abs(rj.tau[a]));
        for (int b = 0; b < 5; ++b) ks = std::max(ks, std::abs(rj.dtau_dF[a][b]));
      }
      for (int a = 0; a < 4; ++a) {
        worst = std::max(worst, std::abs(rd.tau[a] - rj.tau[a]) / ts);
        for (int b = 0; b < 5; ++b) worst = std::max(worst, std::abs(rd.dtau_dF[a][b] - rj.dtau_dF[a][b]) / ks);
        worst = std::max(worst, std::abs(nd.cp_inv[a] - nj.cp_inv[a]));
      }
      worst = std::max({worst, std::abs(nd.eps_p - nj.eps_p), std::abs(nd.internal),
                        std::abs(nd.dissipation - nj.dissipation) / std::max(nj.dissipation, 1.0)});
      hd = nd;
      hj = nj;
    }
    std::printf("  %-6s: max rel. difference DF(alpha = 0) vs J2 %.2e, final eps_p %.4f\n", kind.c_str(), worst,
                hd.eps_p);
    EXPECT_GT(hd.eps_p, 0.05);
    EXPECT_LT(worst, 1e-10) << kind;
    EXPECT_NEAR(df.relative_density(hd), D0, 1e-12);
  }
}

TEST(Porous, InvalidParametersAreRejected) {
  EXPECT_THROW(DeshpandeFleck(E, nu, -0.1, D0, hardening("linear")), std::exception);
  EXPECT_THROW(DeshpandeFleck(E, nu, 1.5, 0.0, hardening("linear")), std::exception);
  EXPECT_THROW(DeshpandeFleck(E, nu, 1.5, 1.2, hardening("linear")), std::exception);
  EXPECT_THROW(DeshpandeFleck(E, nu, 1.5, D0, nullptr), std::exception);
  MaterialParameters p;
  p.model = "deshpande_fleck";
  p.yield_surface_alpha = 2.0;
  p.initial_relative_density = 0.5;
  const auto m = make_material(p);
  ASSERT_EQ(m->name(), "deshpande_fleck");
  const auto* df = dynamic_cast<const DeshpandeFleck*>(m.get());
  ASSERT_NE(df, nullptr);
  EXPECT_EQ(df->alpha(), 2.0);
  EXPECT_EQ(df->initial_relative_density(), 0.5);
}

// Full solver, homogeneous: the cylinder between frictionless plates (as
// tests/fem/test_cylinder.cpp for J2) with the porous model, to 50 % height
// reduction. The field is homogeneous and exactly representable by Q2, so the
// force F = Y pi R0^2 / lambda_z (Kirchhoff tau_zz = -Y, area pi R0^2 l_r^2,
// J = l_r^2 l_z) and the radius R0 l_r, ln l_r = nu_p eps_hat + nu Y / E, must
// hold to the Newton tolerance; asserted 1e-6 (the issue asks for 0.5 %).
TEST(Porous, CylinderHomogeneousCompressionThroughSolver) {
  const double alpha = 1.5, H = 50e6;
  Parameters p = fixtures::cylinder_compression("deshpande_fleck", E, nu, Y0, H);
  p.material.yield_surface_alpha = alpha;
  p.material.initial_relative_density = D0;
  p.output.verbose = false;
  AxisymmetricSolver s(p);
  s.run();
  const double R0 = p.geometry.radius, H0 = p.geometry.cylinder_height;
  const double beta = 1 + alpha * alpha / 9, nu_p = (0.5 - alpha * alpha / 9) / beta;
  auto analytical = [&](double lz, double& radius) {
    const double ez = -std::log(lz);
    const double ep = std::max(0.0, (ez - Y0 / E) / (1 + H / E));
    const double Y = ep > 0 ? Y0 + H * ep : E * ez;
    radius = R0 * std::exp(nu_p * ep + nu * Y / E);
    return Y * M_PI * R0 * R0 / lz;
  };
  double worst_F = 0, radius = 0;
  ASSERT_FALSE(s.curve().empty());
  for (const auto& c : s.curve()) {
    const double F = analytical(1 - c.h / H0, radius);
    worst_F = std::max(worst_F, std::abs(c.F / F - 1));
  }
  ASSERT_NEAR(s.accepted_h() / H0, 0.5, 1e-12);
  analytical(0.5, radius);
  const double worst_r = fixtures::largest_radius_error(s, H0, radius);
  std::printf("  final F %.6e N, radius %.6e m (analytical %.6e m; J2 would give %.6e m)\n", s.curve().back().F,
              s.deformed_radius_at(0.5 * H0), radius, R0 / std::sqrt(0.5));
  std::printf("  max rel. error: force %.2e, radius %.2e\n", worst_F, worst_r);
  EXPECT_LT(worst_F, 1e-6);
  EXPECT_LT(worst_r, 1e-6);
}

// Full solver, granule pair (frictionless symmetry plane), coarse mesh: the
// porous granule loaded to h/R = 0.5 and unloaded to zero force (issue 4,
// part 2); J2 with the same Y loaded to h/R = 0.3 for comparison. Beside "it
// runs", physics that a wrong model fails: with the same uniaxial curve Y the
// porous granule is softer than the J2 one (under the contact the mean stress
// is compressive with |sigma_m| > sigma_e / 3, where the DF surface lies
// inside the von Mises cylinder; measured F_DF/F_J2 = 0.84 at h/R = 0.3), and
// unloading is elastic: the plastic dissipation does not grow and the residual
// approach stays below h_max.
TEST(Porous, GranulePairLoadsToHalfRAndUnloads) {
  auto run = [](const std::string& model, double alpha, double h_max_over_R, bool unload, unsigned steps) {
    Parameters p;
    p.geometry.radius = 50e-6;
    p.geometry.refinement = "coarse";
    p.material = fixtures::linear_hardening(model, E, nu, Y0, 50e6);
    p.material.yield_surface_alpha = alpha;
    p.loading.h_max_over_R = h_max_over_R;
    p.loading.load_steps = steps;
    p.loading.unload = unload;
    p.output.verbose = false;
    std::shared_ptr<DensityRecorder> rec;
    if (model == "deshpande_fleck") {
      const auto df = std::dynamic_pointer_cast<const DeshpandeFleck>(make_material(p.material));
      EXPECT_TRUE(df);
      rec = std::make_shared<DensityRecorder>(df);
    }
    AxisymmetricSolver s(p, rec);
    s.run();
    const double R = p.geometry.radius;
    if (rec) {
      // the contact zone densifies; nothing of a pressed granule dilates much
      std::printf("  relative density over the granule (converged states): %.4f ... %.4f (D0 %.2f)\n", rec->D_min,
                  rec->D_max, p.material.initial_relative_density);
      EXPECT_GT(rec->D_max, 1.2 * p.material.initial_relative_density);
      EXPECT_GT(rec->D_min, 0.9 * p.material.initial_relative_density);
    }
    EXPECT_NEAR(s.summary().h_max / R, h_max_over_R, 1e-12) << model;
    double last = 0, F_03 = 0, diss_max = 0;
    for (const auto& c : s.curve()) {
      if (c.phase == "load") {
        EXPECT_GE(c.F, last) << model << " at h/R " << c.h / R;
        last = c.F;
        diss_max = c.dissipation;
        if (std::abs(c.h / R - 0.3) < 1e-9) F_03 = c.F;
      } else {
        EXPECT_LE(c.dissipation, diss_max * (1 + 1e-3)) << model << " unloading at h/R " << c.h / R;
      }
    }
    std::printf("  %-16s alpha %.1f: F(h/R = 0.3) %.5e N, F_max %.5e N, a_max/R %.4f, h_residual/R %.4f, "
                "steps %u, cutbacks %u, %.1f s\n",
                model.c_str(), alpha, F_03, s.summary().F_max, s.summary().a_max / R, s.summary().h_residual / R,
                s.summary().steps, s.summary().cutbacks, s.summary().wall_time_s);
    if (unload) {
      EXPECT_EQ(s.curve().back().phase, "unload");
      EXPECT_EQ(s.curve().back().F, 0.0);
      EXPECT_GT(s.summary().h_residual, 0.5 * s.summary().h_max);  // mostly plastic
      EXPECT_LT(s.summary().h_residual, s.summary().h_max);
    }
    return F_03;
  };
  const double F_df = run("deshpande_fleck", 1.5, 0.5, true, 20);
  const double F_j2 = run("j2", 0.0, 0.3, false, 10);
  ASSERT_GT(F_j2, 0.0);
  ASSERT_GT(F_df, 0.0);
  EXPECT_LT(F_df, 0.9 * F_j2);
}
