// Unit tests of the finite-strain J2 / Hencky material (issue 3, verification 3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "fem/material/hardening.h"
#include "fem/material/j2_hencky.h"

using namespace greenbody::fem;

namespace {

const double E = 1e9, nu = 0.3, sy = 5e6;

std::shared_ptr<J2Hencky> make(const std::string& kind) {
  std::shared_ptr<const Hardening> h;
  if (kind == "linear") h = std::make_shared<LinearHardening>(sy, 0.05 * E);
  if (kind == "perfect") h = std::make_shared<LinearHardening>(sy, 0.0);
  if (kind == "power") h = std::make_shared<PowerHardening>(sy, 0.002, 4.0);
  if (kind == "table")
    h = std::make_shared<TableHardening>(std::vector<double>{0.0, 0.05, 0.2, 1.0},
                                         std::vector<double>{sy, 1.5 * sy, 2.0 * sy, 2.2 * sy});
  return std::make_shared<J2Hencky>(E, nu, h);  // "elastic": h == nullptr
}

// A generic axisymmetric deformation gradient: stretch + shear in r-z + hoop.
AxiF deformation(double s) {
  return {{1.0 + 0.03 * s, 0.05 * s, -0.02 * s, 1.0 - 0.12 * s, 1.0 + 0.04 * s}};
}

// History after a first plastic step, so the tested step starts from C_p != 1.
History pre_strained(const Material& m) {
  History h0, h1;
  Response r;
  EXPECT_TRUE(m.update(deformation(0.6), h0, h1, r));
  return h1;
}

double tangent_fd_error(const Material& m, const AxiF& F, const History& old, bool expect_plastic) {
  History upd;
  Response r0;
  EXPECT_TRUE(m.update(F, old, upd, r0));
  EXPECT_EQ(r0.plastic, expect_plastic);
  double err = 0.0, scale = 0.0;
  const double d = 1e-6;  // central differences: truncation ~ d^2, round-off ~ 1e-16/d
  for (int b = 0; b < 5; ++b) {
    AxiF Fp = F, Fm = F;
    Fp[b] += d;
    Fm[b] -= d;
    Response rp, rm;
    EXPECT_TRUE(m.update(Fp, old, upd, rp));
    EXPECT_TRUE(m.update(Fm, old, upd, rm));
    for (int a = 0; a < 4; ++a) {
      const double fd = (rp.tau[a] - rm.tau[a]) / (2 * d);
      err = std::max(err, std::abs(fd - r0.dtau_dF[a][b]));
      scale = std::max(scale, std::abs(r0.dtau_dF[a][b]));
    }
  }
  return err / scale;
}

}  // namespace

TEST(Material, TangentMatchesFiniteDifference) {
  // Requirement (issue 3): relative error of the algorithmic tangent < 1e-5.
  for (const std::string kind : {"elastic", "linear", "perfect", "power", "table"}) {
    auto m = make(kind);
    const bool plastic = kind != "elastic";
    const History h = plastic ? pre_strained(*m) : History();
    // elastic state at identity (equal eigenvalues: series branch of ln)
    if (!plastic) {
      const double e0 = tangent_fd_error(*m, identity_F(), h, false);
      std::printf("  %-8s tangent FD rel. error at F = 1: %.2e\n", kind.c_str(), e0);
      EXPECT_LT(e0, 1e-5);
    }
    const double e1 = tangent_fd_error(*m, deformation(1.0), h, plastic);
    std::printf("  %-8s tangent FD rel. error (%s): %.2e\n", kind.c_str(), plastic ? "plastic" : "elastic", e1);
    EXPECT_LT(e1, 1e-5) << kind;
  }
}

TEST(Material, ObjectiveUnderRigidRotation) {
  // tau(Q F) = Q tau(F) Q^T for a rotation Q in the r-z plane; tolerance:
  // round-off only (1e-10 of the stress scale).
  for (const std::string kind : {"elastic", "linear", "power"}) {
    auto m = make(kind);
    const History h = kind == "elastic" ? History() : pre_strained(*m);
    const AxiF F = deformation(1.0);
    History u1, u2;
    Response r, rq;
    ASSERT_TRUE(m->update(F, h, u1, r));
    for (double th : {0.3, 1.2, -2.5}) {
      const double c = std::cos(th), s = std::sin(th);
      const AxiF QF = {{c * F[Frr] - s * F[Fzr], c * F[Frz] - s * F[Fzz], s * F[Frr] + c * F[Fzr],
                       s * F[Frz] + c * F[Fzz], F[Ftt]}};
      ASSERT_TRUE(m->update(QF, h, u2, rq));
      // Q tau Q^T
      const double t11 = r.tau[Trr], t12 = r.tau[Trz], t22 = r.tau[Tzz];
      const double e11 = c * c * t11 - 2 * c * s * t12 + s * s * t22;
      const double e22 = s * s * t11 + 2 * c * s * t12 + c * c * t22;
      const double e12 = c * s * (t11 - t22) + (c * c - s * s) * t12;
      const double scale = std::abs(t11) + std::abs(t22) + std::abs(r.tau[Ttt]);
      EXPECT_NEAR(rq.tau[Trr], e11, 1e-10 * scale);
      EXPECT_NEAR(rq.tau[Tzz], e22, 1e-10 * scale);
      EXPECT_NEAR(rq.tau[Trz], e12, 1e-10 * scale);
      EXPECT_NEAR(rq.tau[Ttt], r.tau[Ttt], 1e-10 * scale);
      EXPECT_NEAR(u2.eps_p, u1.eps_p, 1e-12);
    }
  }
}

TEST(Material, UniaxialLogStrainResponseAndIncompressibleFlow) {
  // Isochoric-plastic uniaxial stretch: F = diag(l_r, l_z, l_r) with l_r chosen
  // by bisection so that tau_rr = 0. Then tau_zz must equal sigma_y(eps_p)
  // (Kirchhoff, yield on tau), eps_p = |ln l_z| - |tau_zz|/E (log strain minus
  // elastic part), and det C_p = 1 (plastic incompressibility). Tolerances:
  // the bisection on l_r (1e-13) and round-off.
  auto m = make("linear");
  const double lz = 0.6;
  History h0, h1;
  Response r;
  double lo = 1.0, hi = 2.0;
  for (int it = 0; it < 200; ++it) {
    const double lr = 0.5 * (lo + hi);
    ASSERT_TRUE(m->update(AxiF{{lr, 0, 0, lz, lr}}, h0, h1, r));
    (r.tau[Trr] > 0 ? hi : lo) = lr;
  }
  ASSERT_TRUE(r.plastic);
  const double H = 0.05 * E;
  const double expected_ep = std::abs(std::log(lz)) - std::abs(r.tau[Tzz]) / E;
  EXPECT_NEAR(h1.eps_p, expected_ep, 1e-9);
  EXPECT_NEAR(-r.tau[Tzz], sy + H * h1.eps_p, 1e-8 * sy);
  const double detCpinv = (h1.cp_inv[0] * h1.cp_inv[2] - h1.cp_inv[1] * h1.cp_inv[1]) * h1.cp_inv[3];
  EXPECT_NEAR(detCpinv, 1.0, 1e-12);
}

TEST(Material, HardeningLaws) {
  PowerHardening p(sy, 0.002, 4.0);
  EXPECT_DOUBLE_EQ(p.yield_stress(0.0), sy);
  EXPECT_NEAR(p.yield_stress(0.03), sy * std::pow(16.0, 0.25), 1e-6);
  const double d = 1e-7;
  EXPECT_NEAR(p.slope(0.01), (p.yield_stress(0.01 + d) - p.yield_stress(0.01 - d)) / (2 * d), 1e-3 * p.slope(0.01));
  TableHardening t({0.0, 0.1, 0.3}, {1.0, 2.0, 2.5});
  EXPECT_DOUBLE_EQ(t.yield_stress(0.05), 1.5);
  EXPECT_DOUBLE_EQ(t.yield_stress(0.2), 2.25);
  EXPECT_DOUBLE_EQ(t.slope(0.5), 2.5);
  EXPECT_THROW(TableHardening({0.1, 0.2}, {1, 2}), std::exception);
}

TEST(Material, SmoothAcrossLogSeriesSwitch) {
  // ln of the r-z block switches from a series to the closed form at
  // (delta/m)^2 = 1e-4, i.e. at a shear-type stretch e ~ 0.005: the stress and
  // the tangent must be continuous there (tolerances: round-off).
  auto m = make("elastic");
  for (double e : {0.004, 0.00499, 0.00501, 0.006, 0.02, 0.1}) {
    const AxiF F = {{1.0 + e, 0.3 * e, 0.1 * e, 1.0 - e, 1.0 + 0.2 * e}};
    const double err = tangent_fd_error(*m, F, History(), false);
    std::printf("  e = %.5f: tangent FD rel. error %.2e\n", e, err);
    EXPECT_LT(err, 1e-5);
  }
}
