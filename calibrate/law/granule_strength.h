#pragma once
// What calibrate identifies beside the normal law: the granule fracture
// threshold (Weibull statistics of fracture tests) and the bond strength
// (pull-off tests of granule pairs).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace greenbody::calibrate {

// ------------------------------------------------------------------ fracture
// fractures.csv: test_id,granule_diameter_m,fracture_force_N,fracture_approach_m
struct FractureTest {
  std::string id;
  double diameter = 0, force = 0, approach = 0;
};
std::vector<FractureTest> read_fracture_tests(const std::filesystem::path& file);

// The criterion: the mean axial stress on the granule's equatorial section,
// sigma = F / (pi R^2). Equilibrium of the half granule cut at its equator: the
// plate force F crosses that section, whatever the stress distribution, so
// sigma is a measured quantity (no FE model in it) and the natural nominal
// strength of a crushed sphere (the same scaling F/R^2 as the Hiramatsu & Oka
// 1966 tensile strength 0.9 F/(pi R^2), which differs by a constant factor only).
// The undeformed R: fem does not yet report the stress state at fracture.
inline constexpr const char* fracture_criterion = "equatorial_mean_axial_stress";
double fracture_stress(const FractureTest& t);

// Two-parameter Weibull threshold with volume scaling (Weibull 1951):
//   P_f(sigma; D) = 1 - exp(-(D/D_ref)^3 (sigma/sigma_0)^m),
// i.e. the scale of a granule of diameter D is sigma_0 (D/D_ref)^(-3/m).
// Maximum likelihood: for fixed m, d lnL/d sigma_0 = 0 gives
// sigma_0^m = sum w_i sigma_i^m / n (w_i = (D_i/D_ref)^3); the profile
// likelihood's derivative n/m + sum ln sigma_i - n sum w s^m ln s / sum w s^m
// is decreasing in m, so its root is found by bisection. Standard errors from
// the observed Fisher information (the Hessian of -lnL in (m, ln sigma_0)).
// The MLE of m is biased high for few samples (Thoman, Bain & Antle 1969; the
// unbiasing factor of ASTM C1239 is about 0.86 at n = 10); it is reported as
// is, with n.
struct WeibullFit {
  double modulus = 0, scale = 0;            // m, sigma_0 at D_ref [Pa]
  double modulus_se = 0, scale_se = 0;      // +inf: not identifiable (n < 2 or all equal)
  double covariance = 0;                    // cov(m, sigma_0)
  double reference_diameter = 0;            // D_ref [m]
  bool volume_scaling = true;
  int samples = 0;
  // Size exponent of the scale: sigma_0(D) = scale (D/D_ref)^size_exponent.
  double size_exponent() const { return volume_scaling ? -3.0 / modulus : 0.0; }
};
// diameters: one per stress (used when volume_scaling); reference_diameter > 0.
WeibullFit fit_weibull(const std::vector<double>& stresses, const std::vector<double>& diameters,
                       double reference_diameter, bool volume_scaling);

// ------------------------------------------------------------------ pull-off
// pulloff.csv: pair_id,granule_diameter_m,h_max_m,pull_off_force_N
struct PullOffTest {
  std::string id;
  double diameter = 0, h_max = 0, force = 0;
};
std::vector<PullOffTest> read_pull_off_tests(const std::filesystem::path& file);

// Strength-controlled bond (Olsson & Larsson 2015, sec. 4): F_b = sigma_b pi a_max^2,
// a_max the contact radius made at h_max. Linear least squares in sigma_b.
struct BondStrengthFit {
  double strength = 0, strength_se = 0;  // sigma_b [Pa]
  double rms_relative = 0;               // RMS((F_fit - F)/F) over the tests
  std::vector<double> contact_radius, predicted;  // per test: a_max [m], F_fit [N]
};
// contact_radius(D, h_max) -> a_max [m] of a pair of granules of diameter D.
BondStrengthFit fit_bond_strength(const std::vector<PullOffTest>& tests,
                                  const std::function<double(double, double)>& contact_radius);

}  // namespace greenbody::calibrate
