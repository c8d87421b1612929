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
// The FE plate run of a fracture test goes this factor past its deepest
// fracture approach h/R, and fem runs h/R < fem_max_h_over_R: so the reader
// refuses a test with fracture_run_margin h/R >= fem_max_h_over_R, naming its line.
constexpr double fracture_run_margin = 1.02;
constexpr double fem_max_h_over_R = 0.6;
// Throws io::InputError (file:line, column, problem, fix) on a missing column,
// text or NaN in a number, a diameter or force <= 0, an approach <= 0 or beyond
// what the FE plate run reaches, fewer than 2 tests.
std::vector<FractureTest> read_fracture_tests(const std::filesystem::path& file);

// The criterion is the DEM's (dem/stages/fracture.h, dem::fracture_criterion_name):
// the equivalent plate force F_eq = (2 pi R^2 / 3)(sigma_1 - sigma_3) of the
// granule's Love–Weber average stress, R the undeformed radius, the stress
// referred to the undeformed volume V = 4/3 pi R^3 as in the DEM (the FE's
// sum of t (x) x over the boundary divided by V, not by the current v). It is
// evaluated on the FE plate-test state at the measured fracture approach (fem
// granule_stress.csv of a greenbody-fem plate run at the identified material),
// so the threshold written to /fracture is in the DEM's units (N) and measure.
// For a rigid sphere between frictionless plates F_eq = F; the FE granule is
// flattened (sigma_LW,zz = -F H / v, H < 2R) and the plate friction adds a
// lateral sigma_LW,xx, so F_eq,FE differs from the measured force F.

// The loading rows of a greenbody-fem plate run's granule_stress.csv (fem/granule_stress.h),
// run at granule radius `radius`.
struct PlateStressHistory {
  double radius = 0;                                // R of the FE run [m]
  std::vector<double> h, F;                         // approach [m], plate force [N]
  std::vector<double> love_weber_zz, love_weber_xx; // Love–Weber stress [Pa] (axial, lateral Cartesian)
  std::vector<double> volume;                       // current volume v of the granule [m^3] (the LW stress's)
  std::vector<double> sigma1_max, sigma1_r, sigma1_z;  // largest principal stress [Pa], where [m]
};
PlateStressHistory read_plate_stress_history(const std::filesystem::path& granule_stress_csv, double radius);

// The FE state of one fracture test at its fracture approach: the run's rows
// linearly interpolated at h/R (from the unloaded state below the first row),
// scaled to the test's diameter by self-similarity (stresses equal at equal
// h/R, forces ~ R^2, lengths ~ R).
struct FractureState {
  double fe_force = 0;          // FE plate force at the approach [N]
  double equivalent_force = 0;  // F_eq,FE [N]: the DEM criterion's value (on the undeformed volume)
  double sigma1_max = 0;        // largest principal Cauchy stress in the granule [Pa]
  double sigma1_r = 0, sigma1_z = 0;  // its place [m] (current radius, height above the plate)
  double love_weber_mean = 0;   // (2 sigma_xx + sigma_zz)/3 of the Love–Weber stress [Pa] (< 0: compression)
};
// Throws io::InputError when the approach lies beyond the run.
FractureState fracture_state(const FractureTest& t, const PlateStressHistory& fe);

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

// The same in forces, with the DEM's size law F_f = F_0 (D/D_ref)^k w
// (dem/stages/fracture.h): a stress ~ F/D^2 of volume-scaled Weibull strength
// gives k = 2 - 3/m; without volume scaling k = 2 (equal strength F/D^2 at
// every size). Fitted as fit_weibull of the forces brought to D_ref,
// F (D_ref/D)^2, so scale and scale_se are F_0 in N.
struct WeibullForceFit {
  WeibullFit fit;  // scale = F_0 [N] at D_ref
  double size_exponent() const { return 2.0 + fit.size_exponent(); }  // k
};
WeibullForceFit fit_weibull_forces(const std::vector<double>& forces, const std::vector<double>& diameters,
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
