#pragma once
// Identification of the granule material from plate tests: Ceres least squares
// of simulated plate-test curves against every measured test, each granule at
// its own diameter (DESIGN.md, calibrate 1).
//
// * Parameters are the logarithms of E, sigma_y0 and H (and, for the porous
//   Deshpande-Fleck granule, of its yield-surface shape alpha): positive by
//   construction, and relative steps mean the same for all of them.
// * One residual block per test; residuals (F_model - F_i)/sigma_i with the
//   estimated noise sigma_i, under a Huber loss (a few outliers in test data
//   must not drag the fit).
// * Jacobians by central differences in log space, all runs of one evaluation
//   point (every test, every perturbation) sent to the model as one batch from
//   a Ceres EvaluationCallback, so an FE model runs them on all cores.
// * Standard errors and correlations from ceres::Covariance (DENSE_SVD); a
//   rank-deficient Jacobian is reported as "not identifiable", never a crash.
#include <string>
#include <vector>

#include "calibrate/material/plate_model.h"
#include "calibrate/material/plate_tests.h"

namespace greenbody::calibrate {

struct MaterialFitOptions {
  MaterialModel model = MaterialModel::j2;
  double poisson_ratio = 0.3;          // fixed: force–approach data do not determine it
  // deshpande_fleck only: D0 (given: it does not change the fem's curve),
  // alpha's start (0: the better of 0.5 and 1.5 on the start grid) and
  // whether alpha is fitted (false: kept at its start).
  double initial_relative_density = 0.48;
  double yield_surface_alpha = 0;
  bool fit_yield_surface_alpha = true;
  bool fit_hardening = true;           // false: H stays at its initial value
  int max_iterations = 30;
  double huber_scale = 3.0;            // in units of the noise sigma
  double log_step = 0.01;              // central-difference step in ln(parameter)
  bool start_grid = true;              // start from the best of a 3 x 3 (sigma_y0, H) grid around the guess
  // Convergence, tested after every accepted Levenberg-Marquardt step (see
  // fit_material): the largest change of ln(parameter), i.e. the relative
  // change of each parameter, below parameter_tolerance, or the cost's
  // relative decrease below cost_tolerance.
  double parameter_tolerance = 1e-3;
  double cost_tolerance = 1e-4;
  // ... or the Gauss-Newton step still to go from the accepted point (its
  // Jacobian is at hand) shorter than step_tolerance standard errors, i.e.
  // sqrt(delta^T C^-1 delta) with C the reported covariance: the next step
  // cannot move the parameters by more than that fraction of their
  // uncertainty, so it is not taken (saves its candidate and Jacobian runs).
  // 0: off.
  double step_tolerance = 0.1;
  // ... or, after a rejected step, the rejected candidate moves no parameter by
  // more than parameter_tolerance (relative, as above): Levenberg-Marquardt
  // would only try shorter steps from the accepted point, so the fit ends
  // there (fit_material). false: off (tests, measurements).
  bool stop_on_small_rejected_steps = true;
  bool verbose = true;                 // a progress line per iteration
};

struct FittedParameter {
  std::string name, unit;
  double initial = 0, value = 0;
  double standard_error = 0;   // +inf: no covariance for it (rank deficient); 0: held fixed
  bool fitted = true;
  // false when fitted and the Jacobian is rank deficient in it, or its
  // standard error exceeds its value (SE of ln(value) > 1)
  bool identifiable = true;
};

struct TestResidual {
  std::string id;
  double rms_relative = 0;   // RMS(F_model - F)/F_max
  double rms_scaled = 0;     // RMS of (F_model - F)/sigma
};

struct MaterialFitResult {
  MaterialModel model = MaterialModel::j2;
  PlateMaterial initial, material;
  std::vector<FittedParameter> parameters;
  std::vector<double> correlation;   // row-major, parameters x parameters; empty if not identifiable
  bool identifiable = true;
  std::string identifiability_note;
  std::vector<TestResidual> residuals;
  double final_cost = 0;         // Ceres' (Huber) cost: 1/2 sum rho(r^2) of the noise-scaled residuals
  std::size_t samples = 0;       // residuals: every force sample of every test
  int free_parameters = 0;
  int iterations = 0;
  int rejected_steps = 0;        // Levenberg-Marquardt candidates rejected (each cost one model point, no Jacobian)
  int model_runs = 0;
  std::string termination;   // why the fit stopped (our convergence test or Ceres' message)
  bool converged = false;    // a convergence test stopped it (not max_iterations, time or failure)
};

// Physically based start: Storåkers' fully plastic plate contact (each plate
// indents the granule by h/2, F = 3 sigma pi a^2, a^2 = 2 c^2 R h/2) on the
// loading slope gives sigma_y0 (and H from how it grows with Tabor's
// representative strain 0.2 a/R); Thornton–Ning's elastic recovery
// h_max - h_r = 2 * 3 F_max/(4 E* a_max) (rigid plates: E* = E/(1 - nu^2))
// gives E.
J2Material initial_guess(const std::vector<PlateTest>& tests, double poisson_ratio);
// The same E, sigma_y0, H as the start of a fit of options.model.
PlateMaterial initial_guess(const std::vector<PlateTest>& tests, const MaterialFitOptions& options);
// The lowest-cost material of the guess and a 3 x 3 grid of (sigma_y0, H)
// around it (porous granule: each at alpha 0.5 and 1.5 unless
// options.yield_surface_alpha > 0), evaluated as one batch of the model.
J2Material best_start_on_grid(const std::vector<PlateTest>& tests, PlateTestModel& model, const J2Material& guess,
                              const MaterialFitOptions& options);

MaterialFitResult fit_material(const std::vector<PlateTest>& tests, PlateTestModel& model,
                               const MaterialFitOptions& options = {});
MaterialFitResult fit_material(const std::vector<PlateTest>& tests, PlateTestModel& model, const J2Material& start,
                               const MaterialFitOptions& options);

// Model selection between the J2 and the porous granule (fit.model = compare):
// both fitted to the same tests, ranked by the Bayesian information criterion
// BIC = 2 cost + k ln n (Schwarz 1978), 2 cost = chi^2 = -2 ln L + const for
// the noise-scaled residuals (Huber: the robust likelihood), k free
// parameters, n samples. BIC, not AIC (2 k): the models are nested (alpha -> 0
// is J2) and n is in the hundreds, so AIC's penalty of 2 per parameter lets
// the porous model win on FE discretisation noise alone; BIC's ln n ~ 5-6
// asks the extra parameter to explain the data, and it picks the true model
// as n grows (consistency), which AIC does not.
struct ModelComparison {
  MaterialFitResult j2, deshpande_fleck;
  double bic_j2 = 0, bic_deshpande_fleck = 0;
  MaterialModel better = MaterialModel::j2;
  std::string deshpande_fleck_start;  // where the porous fit started: "the j2 fit" or "the porous start grid"
  // Only a converged losing fit decides the ranking: an unconverged fit's cost
  // is an upper bound of what that model can do, so losing with it proves
  // nothing (the winner's fit need not have converged: more iterations could
  // only widen its lead).
  bool decisive() const { return (better == MaterialModel::j2 ? deshpande_fleck : j2).converged; }
  const MaterialFitResult& best() const { return better == MaterialModel::j2 ? j2 : deshpande_fleck; }
};
double bayesian_information_criterion(const MaterialFitResult& fit);
// options.model is ignored: both are fitted, J2 from its automatic start (or
// j2_start), the porous granule from the lowest-cost start of the J2 fit's E,
// sigma_y0, H at alpha 0.5 and 1.5 (or options.yield_surface_alpha) and the
// porous start grid (best_start_on_grid's candidates for the porous guess),
// all evaluated in one batch.
ModelComparison compare_models(const std::vector<PlateTest>& tests, PlateTestModel& model,
                               const MaterialFitOptions& options);
ModelComparison compare_models(const std::vector<PlateTest>& tests, PlateTestModel& model,
                               const MaterialFitOptions& options, const PlateMaterial& j2_start);

// The model's force at every sample of the test (loading and unloading).
std::vector<double> predicted_forces(const PlateTest& test, const PlateCurve& curve);

}  // namespace greenbody::calibrate
