#include "calibrate/law/granule_strength.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Core>

#include "common/csv.h"
#include "common/errors.h"
#include "dem/stages/fracture.h"

namespace greenbody::calibrate {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
using config::Range;
using io::ColumnSpec;
}  // namespace

std::vector<FractureTest> read_fracture_tests(const std::filesystem::path& file) {
  const auto t = io::read_csv(file, {ColumnSpec::text("test_id"), ColumnSpec::real("granule_diameter_m", Range::above(0)),
                                     ColumnSpec::real("fracture_force_N", Range::above(0)),
                                     ColumnSpec::real("fracture_approach_m", Range::above(0))});
  std::vector<FractureTest> tests;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    tests.push_back({t.text("test_id")[i], t.real("granule_diameter_m")[i], t.real("fracture_force_N")[i],
                     t.real("fracture_approach_m")[i]});
    const double h_over_R = tests.back().approach / (tests.back().diameter / 2);
    if (!(fracture_run_margin * h_over_R < fem_max_h_over_R)) {
      char b[512];
      std::snprintf(b, sizeof b,
                    ": column 'fracture_approach_m': %.4g m is h/R = %.4g of the %.4g m granule, beyond what the FE "
                    "plate run can reach (it goes %.0f %% past the fracture and fem runs h/R < %.2g, so the approach "
                    "must stay below %.4g m = %.4g D). Fix: give the approach in m (the reduction of the plate gap "
                    "at fracture) and check the diameter column",
                    tests.back().approach, h_over_R, tests.back().diameter, 100 * (fracture_run_margin - 1),
                    fem_max_h_over_R, fem_max_h_over_R / fracture_run_margin * tests.back().diameter / 2,
                    fem_max_h_over_R / fracture_run_margin / 2);
      throw io::InputError(t.where(i) + b);
    }
  }
  if (tests.size() < 2)
    throw io::InputError(file.string() + ": " + std::to_string(tests.size()) +
                         " fracture tests; a Weibull fit needs at least 2 (better 10 or more)");
  return tests;
}

PlateStressHistory read_plate_stress_history(const std::filesystem::path& file, double radius) {
  // The columns of fem/output.cpp (granule_stress.csv), in order.
  std::vector<ColumnSpec> columns;
  for (const char* k : {"h_m", "F_N", "volume_m3", "height_m", "sigma1_max_Pa", "sigma1_r_m", "sigma1_z_m",
                        "sigma_rr_mean_Pa", "sigma_tt_mean_Pa", "sigma_zz_mean_Pa", "love_weber_zz_Pa",
                        "love_weber_xx_Pa"})
    columns.push_back(ColumnSpec::real(k));
  columns.push_back(ColumnSpec::text("phase"));
  const auto t = io::read_csv(file, columns, io::TrailingColumns::ignored);
  PlateStressHistory s;
  s.radius = radius;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.text("phase")[i] != "load") continue;
    if (!s.h.empty() && !(t.real("h_m")[i] > s.h.back()))
      throw io::InputError(t.where(i) + ": column 'h_m': the loading approach must increase");
    s.h.push_back(t.real("h_m")[i]);
    s.F.push_back(t.real("F_N")[i]);
    s.love_weber_zz.push_back(t.real("love_weber_zz_Pa")[i]);
    s.love_weber_xx.push_back(t.real("love_weber_xx_Pa")[i]);
    s.volume.push_back(t.real("volume_m3")[i]);
    s.sigma1_max.push_back(t.real("sigma1_max_Pa")[i]);
    s.sigma1_r.push_back(t.real("sigma1_r_m")[i]);
    s.sigma1_z.push_back(t.real("sigma1_z_m")[i]);
  }
  if (s.h.empty()) throw io::InputError(file.string() + ": no loading rows (phase 'load')");
  return s;
}

FractureState fracture_state(const FractureTest& t, const PlateStressHistory& fe) {
  const double R = t.diameter / 2, scale = R / fe.radius;
  const double x = t.approach / R;  // h/R, the same state in the FE run at h = x R_fe
  const double h = x * fe.radius;
  if (h > fe.h.back() * (1 + 1e-9))
    throw io::InputError("fracture test " + t.id + ": approach h/R = " + std::to_string(x) +
                         " lies beyond the FE plate run (h/R up to " + std::to_string(fe.h.back() / fe.radius) + ")");
  // Linear interpolation, from the unloaded state (all zero) below the first row.
  const auto k = static_cast<std::size_t>(std::lower_bound(fe.h.begin(), fe.h.end(), h) - fe.h.begin());
  const auto at = [&](const std::vector<double>& v) {
    if (k == 0) return v[0] * h / fe.h[0];
    if (k >= v.size()) return v.back();
    const double s = (h - fe.h[k - 1]) / (fe.h[k] - fe.h[k - 1]);
    return v[k - 1] + s * (v[k] - v[k - 1]);
  };
  FractureState f;
  f.fe_force = at(fe.F) * scale * scale;
  const double zz = at(fe.love_weber_zz), xx = at(fe.love_weber_xx);
  // The DEM's Love–Weber stress divides by the undeformed volume (it knows no
  // other; Engine::love_weber_stress): refer the FE's to it, v/V0 ~ 0.998.
  const double to_undeformed = (k == 0 ? fe.volume[0] : at(fe.volume)) / (4.0 / 3.0 * M_PI * std::pow(fe.radius, 3));
  f.equivalent_force = dem::equivalent_plate_force(
      to_undeformed * Eigen::Vector3d(xx, xx, zz).asDiagonal().toDenseMatrix(), R);
  f.love_weber_mean = (2 * xx + zz) / 3;
  // The largest principal stress jumps between quadrature points as the
  // contact grows; the nearer row's value and place, not a blend of two places.
  const std::size_t near = k == 0 ? 0 : k >= fe.h.size() ? fe.h.size() - 1
                                       : (h - fe.h[k - 1] < fe.h[k] - h ? k - 1 : k);
  f.sigma1_max = fe.sigma1_max[near];
  f.sigma1_r = fe.sigma1_r[near] * scale;
  f.sigma1_z = fe.sigma1_z[near] * scale;
  return f;
}

WeibullFit fit_weibull(const std::vector<double>& sigma, const std::vector<double>& D, double D_ref, bool scaling) {
  const std::size_t count = sigma.size();
  const double n = static_cast<double>(count);
  if (count < 2 || D.size() != count || !(D_ref > 0)) throw std::invalid_argument("fit_weibull: need >= 2 stresses, one diameter each");
  WeibullFit fit;
  fit.reference_diameter = D_ref;
  fit.volume_scaling = scaling;
  fit.samples = static_cast<int>(count);
  std::vector<double> w(count), ln_t(count);
  const double s_max = *std::max_element(sigma.begin(), sigma.end());
  for (std::size_t i = 0; i < count; ++i) {
    w[i] = scaling ? std::pow(D[i] / D_ref, 3) : 1.0;
    ln_t[i] = std::log(sigma[i] / s_max);  // t = sigma/sigma_max <= 1: no overflow of t^m
  }
  const double sum_ln_t = [&] { double s = 0; for (double v : ln_t) s += v; return s; }();
  const auto profile_slope = [&](double m) {  // d lnL_profile / dm
    double S = 0, Sl = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const double u = w[i] * std::exp(m * ln_t[i]);
      S += u, Sl += u * ln_t[i];
    }
    return n / m + sum_ln_t - n * Sl / S;
  };
  double lo = std::log(1e-3), hi = std::log(1e4);
  if (!(profile_slope(std::exp(hi)) < 0)) {  // all stresses (nearly) equal: no scatter to estimate m from
    fit.modulus = std::exp(hi);
    fit.scale = s_max;
    fit.modulus_se = fit.scale_se = inf;
    return fit;
  }
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (profile_slope(std::exp(mid)) > 0 ? lo : hi) = mid;
  }
  const double m = std::exp(0.5 * (lo + hi));
  double S = 0;
  for (std::size_t i = 0; i < count; ++i) S += w[i] * std::exp(m * ln_t[i]);
  const double ln_scale = std::log(s_max) + std::log(S / n) / m;
  fit.modulus = m;
  fit.scale = std::exp(ln_scale);
  // Observed information in (m, theta = ln sigma_0), u_i = w_i (sigma_i/sigma_0)^m, L_i = ln(sigma_i/sigma_0):
  // J_mm = n/m^2 + sum u L^2, J_tt = m^2 sum u (= m^2 n), J_mt = -m sum u L.
  double Su = 0, SuL = 0, SuLL = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const double L = std::log(sigma[i]) - ln_scale;
    const double u = w[i] * std::exp(m * L);
    Su += u, SuL += u * L, SuLL += u * L * L;
  }
  const double Jmm = n / (m * m) + SuLL, Jtt = m * m * Su, Jmt = -m * SuL;
  const double det = Jmm * Jtt - Jmt * Jmt;
  if (!(det > 0)) {
    fit.modulus_se = fit.scale_se = inf;
    return fit;
  }
  fit.modulus_se = std::sqrt(Jtt / det);
  fit.scale_se = fit.scale * std::sqrt(Jmm / det);
  fit.covariance = fit.scale * (-Jmt / det);
  return fit;
}

WeibullForceFit fit_weibull_forces(const std::vector<double>& F, const std::vector<double>& D, double D_ref,
                                   bool scaling) {
  std::vector<double> at_reference(F.size());
  for (std::size_t i = 0; i < F.size() && i < D.size(); ++i) at_reference[i] = F[i] * std::pow(D_ref / D[i], 2);
  return {fit_weibull(at_reference, D, D_ref, scaling)};
}

std::vector<PullOffTest> read_pull_off_tests(const std::filesystem::path& file) {
  const auto t = io::read_csv(file, {ColumnSpec::text("pair_id"), ColumnSpec::real("granule_diameter_m", Range::above(0)),
                                     ColumnSpec::real("h_max_m", Range::above(0)),
                                     ColumnSpec::real("pull_off_force_N", Range::above(0))});
  std::vector<PullOffTest> tests;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    tests.push_back({t.text("pair_id")[i], t.real("granule_diameter_m")[i], t.real("h_max_m")[i],
                     t.real("pull_off_force_N")[i]});
    if (tests.back().h_max >= tests.back().diameter)
      throw io::InputError(t.where(i) + ": column 'h_max_m': the approach of a pair must stay below the granule "
                                        "diameter (h_max/R <= 0.6 is what fem runs)");
  }
  if (tests.empty()) throw io::InputError(file.string() + ": no pull-off rows");
  return tests;
}

BondStrengthFit fit_bond_strength(const std::vector<PullOffTest>& tests,
                                  const std::function<double(double, double)>& contact_radius) {
  // The scatter of pull-off forces is relative (it grows with the force), so
  // minimise sum ((sigma_b A_i - F_i)/F_i)^2, A_i = pi a_i^2:
  // sigma_b = sum(A/F) / sum((A/F)^2).
  BondStrengthFit fit;
  double S1 = 0, S2 = 0;
  for (const auto& t : tests) {
    const double a = contact_radius(t.diameter, t.h_max);
    fit.contact_radius.push_back(a);
    const double q = M_PI * a * a / t.force;
    S1 += q, S2 += q * q;
  }
  if (!(S2 > 0)) throw io::InputError("pull-off fit: the FE contact radius at the tests' h_max is zero");
  fit.strength = S1 / S2;
  double ss = 0;
  for (std::size_t i = 0; i < tests.size(); ++i) {
    fit.predicted.push_back(fit.strength * M_PI * fit.contact_radius[i] * fit.contact_radius[i]);
    const double r = fit.predicted[i] / tests[i].force - 1;
    ss += r * r;
  }
  fit.rms_relative = std::sqrt(ss / static_cast<double>(tests.size()));
  fit.strength_se = tests.size() > 1 ? std::sqrt(ss / static_cast<double>(tests.size() - 1) / S2) : inf;
  return fit;
}

}  // namespace greenbody::calibrate
