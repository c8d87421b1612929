#include "calibrate/material/material_fit.h"

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

namespace greenbody::calibrate {

namespace {

constexpr double storakers_c2 = 1.43;  // Storåkers et al. (1997): a^2 = 2 c^2 R* delta
constexpr int max_parameters = 4;  // ln E, ln sigma_y0, ln H [, ln alpha]
const char* const parameter_names[max_parameters] = {"youngs_modulus_Pa", "yield_stress_Pa", "hardening_modulus_Pa",
                                                     "yield_surface_alpha"};
const char* const parameter_units[max_parameters] = {"Pa", "Pa", "Pa", ""};
constexpr int alpha_index = 3;

int parameter_count(MaterialModel model) { return model == MaterialModel::deshpande_fleck ? 4 : 3; }

// The material at x = ln(parameters); `base` gives the model and what is not
// fitted (nu, D0).
PlateMaterial material_of(const double* x, const PlateMaterial& base) {
  PlateMaterial m = base;
  m.youngs_modulus = std::exp(x[0]);
  m.yield_stress = std::exp(x[1]);
  m.hardening_modulus = std::exp(x[2]);
  if (base.model == MaterialModel::deshpande_fleck) m.yield_surface_alpha = std::exp(x[alpha_index]);
  return m;
}

double parameter_value(const PlateMaterial& m, int k) {
  const double v[max_parameters] = {m.youngs_modulus, m.yield_stress, m.hardening_modulus, m.yield_surface_alpha};
  return v[k];
}

// Least-squares line y = a + b x.
std::pair<double, double> fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  const double b = sxx > 0 ? sxy / sxx : 0;
  return {my - b * mx, b};
}

// Runs every model evaluation of one Ceres evaluation point in one batch.
class BatchEvaluator : public ceres::EvaluationCallback {
 public:
  BatchEvaluator(const std::vector<PlateTest>& tests, PlateTestModel& model, const double* x, const PlateMaterial& base,
                 const MaterialFitOptions& options, const std::vector<int>& free)
      : tests_(tests), model_(model), x_(x), base_(base), n_(parameter_count(base.model)), options_(options),
        free_(free) {}

  void PrepareForEvaluation(bool jacobians, bool new_point) override {
    if (!new_point && (!jacobians || have_jacobians_)) return;
    std::vector<std::vector<double>> points{std::vector<double>(x_, x_ + n_)};
    if (jacobians)
      for (const int k : free_)
        for (const double sign : {+1.0, -1.0}) {
          auto p = points.front();
          p[k] += sign * options_.log_step;
          points.push_back(p);
        }
    std::vector<PlateRun> batch;
    for (const auto& p : points)
      for (const auto& t : tests_) batch.push_back({material_of(p.data(), base_), t.diameter, t.h_max()});
    // Ceres asks for residuals only at a trust-region candidate: one point
    // (the FE model shares one run among tests at equal h_max/R).
    if (options_.verbose) {
      std::printf("fit: %s: %zu point%s x %zu tests\n",
                  jacobians ? "residuals + central-difference Jacobian"
                  : at_solution_ ? "residuals at the solution"
                                 : "candidate, residuals only",
                  points.size(), points.size() == 1 ? "" : "s", tests_.size());
      std::fflush(stdout);
    }
    const auto curves = model_.run(batch);
    runs_ += static_cast<int>(batch.size());
    if (!jacobians && !at_solution_) candidate_ = points.front();
    predictions_.assign(points.size(), {});
    for (std::size_t p = 0; p < points.size(); ++p)
      for (std::size_t t = 0; t < tests_.size(); ++t)
        predictions_[p].push_back(predicted_forces(tests_[t], curves[p * tests_.size() + t]));
    have_jacobians_ = jacobians;
  }

  // predictions at the point (p = 0), or at x +- step e_free[j] (p = 1 + 2j, 2 + 2j).
  const std::vector<double>& prediction(std::size_t p, std::size_t test) const { return predictions_[p][test]; }
  int runs() const { return runs_; }
  // The largest |ln p_candidate - ln p| of the last trust-region candidate
  // (residuals only) from the point x (the accepted one); +inf before any.
  double largest_change_of_candidate(const double* x) const {
    if (candidate_.empty()) return std::numeric_limits<double>::infinity();
    double change = 0;
    for (int k = 0; k < n_; ++k) change = std::max(change, std::abs(candidate_[static_cast<std::size_t>(k)] - x[k]));
    return change;
  }
  // The per-test residuals at the solution (after Ceres): the model at x, once more.
  void evaluate_at_solution() {
    at_solution_ = true;
    PrepareForEvaluation(false, true);
  }

  // Length of the Gauss-Newton step from the current point in standard
  // errors, sqrt(delta^T C^-1 delta), C = s (J^T W J)^-1 the covariance
  // fit_material reports (s = max(1, reduced chi^2)), from the residuals and
  // the central-difference Jacobian of the last batch; W: the Huber loss's
  // IRLS weights min(1, c/|r|). Equals sqrt(2 dCost / s), dCost the cost
  // decrease the linearised model predicts (the Newton decrement; Nocedal &
  // Wright 2006, sec. 10.3). +inf without a Jacobian at this point.
  double gauss_newton_step_in_standard_errors(double huber_scale) const {
    if (!have_jacobians_ || predictions_.empty()) return std::numeric_limits<double>::infinity();
    const auto nf = static_cast<Eigen::Index>(free_.size());
    Eigen::MatrixXd JtWJ = Eigen::MatrixXd::Zero(nf, nf);
    Eigen::VectorXd JtWr = Eigen::VectorXd::Zero(nf), J(nf);
    double chi2 = 0;
    std::size_t samples = 0;
    for (std::size_t t = 0; t < tests_.size(); ++t) {
      const PlateTest& test = tests_[t];
      for (std::size_t i = 0; i < test.force.size(); ++i, ++samples) {
        const double r = (predictions_[0][t][i] - test.force[i]) / test.noise[i];
        const double a = std::abs(r);
        const double w = a <= huber_scale ? 1.0 : huber_scale / a;
        chi2 += a <= huber_scale ? r * r : 2 * huber_scale * a - huber_scale * huber_scale;
        for (Eigen::Index j = 0; j < nf; ++j)
          J(j) = (predictions_[1 + 2 * j][t][i] - predictions_[2 + 2 * j][t][i]) / (2 * options_.log_step * test.noise[i]);
        JtWJ += w * J * J.transpose();
        JtWr += w * r * J;
      }
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(JtWJ);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::numeric_limits<double>::infinity();
    const double two_decrease = JtWr.dot(ldlt.solve(JtWr));
    const double dof = static_cast<double>(samples) - static_cast<double>(nf);
    const double s = std::max(1.0, dof > 0 ? chi2 / dof : 1.0);
    return std::isfinite(two_decrease) ? std::sqrt(std::max(two_decrease, 0.0) / s)
                                       : std::numeric_limits<double>::infinity();
  }

 private:
  const std::vector<PlateTest>& tests_;
  PlateTestModel& model_;
  const double* x_;
  PlateMaterial base_;
  int n_;
  const MaterialFitOptions& options_;
  const std::vector<int>& free_;
  std::vector<std::vector<std::vector<double>>> predictions_;
  std::vector<double> candidate_;
  bool have_jacobians_ = false;
  bool at_solution_ = false;
  int runs_ = 0;
};

// One residual block per test: (F_model - F_i) / sigma_i for every sample.
class TestResiduals : public ceres::CostFunction {
 public:
  TestResiduals(const PlateTest& test, std::size_t index, const BatchEvaluator& evaluator, const std::vector<int>& free,
                double step, int n_parameters)
      : test_(test), index_(index), evaluator_(evaluator), free_(free), step_(step), n_(n_parameters) {
    set_num_residuals(static_cast<int>(test.force.size()));
    mutable_parameter_block_sizes()->push_back(n_parameters);
  }
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    const auto& F = evaluator_.prediction(0, index_);
    const std::size_t n = test_.force.size();
    for (std::size_t i = 0; i < n; ++i) residuals[i] = (F[i] - test_.force[i]) / test_.noise[i];
    if (jacobians && jacobians[0]) {
      const auto np = static_cast<std::size_t>(n_);
      std::fill(jacobians[0], jacobians[0] + n * np, 0.0);
      for (std::size_t j = 0; j < free_.size(); ++j) {
        const auto& plus = evaluator_.prediction(1 + 2 * j, index_);
        const auto& minus = evaluator_.prediction(2 + 2 * j, index_);
        for (std::size_t i = 0; i < n; ++i)
          jacobians[0][i * np + static_cast<std::size_t>(free_[j])] = (plus[i] - minus[i]) / (2 * step_ * test_.noise[i]);
      }
    }
    return true;
  }

 private:
  const PlateTest& test_;
  std::size_t index_;
  const BatchEvaluator& evaluator_;
  const std::vector<int>& free_;
  double step_;
  int n_;
};

// Progress line and convergence test per iteration. Ceres' own tests do not
// fire on this problem: its parameter_tolerance compares the step with
// |x| = |(ln E, ln sigma_y0, ln H)| ~ 30, so 1e-6 asks for relative changes
// of 3e-5, and function_tolerance 1e-8 for cost changes of 1e-8, both far
// below what FE curves resolve (their load steps and mesh make the cost
// non-smooth on that scale: the fit then takes and rejects steps that change
// nothing). Here: every parameter's relative change (a step in ln p) below
// parameter_tolerance, or the relative cost decrease below cost_tolerance, on
// an accepted step, stops the solver; so does a Gauss-Newton step still to go
// (from the Jacobian Ceres has just evaluated at the accepted point) shorter
// than step_tolerance standard errors: that step would only confirm the
// solution. (On the bundled coarse fit, 2026-12-13, the step to go stayed at
// 0.88-0.89 SE from iteration 4 on while every Gauss-Newton candidate was
// rejected: the FE cost is not smooth on that scale; bench/calibrate/README.md.)
// Such a tail ends by the rejected-step rule: a rejected candidate that moves
// no parameter by more than parameter_tolerance stops the fit at the accepted
// point. Levenberg-Marquardt only shrinks its trust region after a rejection
// (the step length falls monotonically as the damping grows; Nocedal & Wright
// 2006, sec. 4.3, 10.3) until it accepts a step from this same point, so whatever
// step it takes next is shorter still and would stop the fit by the parameter
// rule; the candidates in between only cost FE runs. (The accepted step before
// them was longer than the tolerance: otherwise the parameter rule had fired.)
class Convergence : public ceres::IterationCallback {
 public:
  Convergence(const double* x, const PlateMaterial& base, const MaterialFitOptions& options,
              const BatchEvaluator& evaluator)
      : x_(x), base_(base), n_(parameter_count(base.model)), options_(options), evaluator_(evaluator) {
    std::copy(x, x + n_, previous_);
  }
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (options_.verbose) {
      const PlateMaterial m = material_of(x_, base_);
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      char alpha[64] = "";
      if (m.model == MaterialModel::deshpande_fleck) std::snprintf(alpha, sizeof alpha, "  alpha %8.4f", m.yield_surface_alpha);
      std::printf("fit %3d  cost %11.5e  |grad| %9.3e  E %10.4e  sigma_y0 %10.4e  H %10.4e%s  runs %4d  %7.1f s%s\n",
                  s.iteration, s.cost, s.gradient_max_norm, m.youngs_modulus, m.yield_stress, m.hardening_modulus,
                  alpha, evaluator_.runs(), t, s.iteration > 0 && !s.step_is_successful ? "  (step rejected)" : "");
      std::fflush(stdout);
    }
    if (s.iteration > 0 && !s.step_is_successful) {
      ++rejected_;
      ++rejected_in_a_row_;
      // x_ holds the accepted point again (update_state_every_iteration).
      const double candidate_change = evaluator_.largest_change_of_candidate(x_);
      if (!options_.stop_on_small_rejected_steps || !(candidate_change < options_.parameter_tolerance))
        return ceres::SOLVER_CONTINUE;
      char why[256];
      std::snprintf(why, sizeof why,
                    "converged: the rejected candidate's largest relative parameter change %.3g < "
                    "parameter_tolerance %.3g (iteration %d, %d candidate%s rejected since the last accepted step)",
                    candidate_change, options_.parameter_tolerance, s.iteration, rejected_in_a_row_,
                    rejected_in_a_row_ == 1 ? "" : "s");
      reason_ = why;
      if (options_.verbose) std::printf("fit: %s\n", why);
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    rejected_in_a_row_ = 0;
    // Ceres evaluated the Jacobian at an accepted point (and at the start)
    // before calling back: the step still to go is known without a model run.
    const double step_to_go =
        options_.step_tolerance > 0 ? evaluator_.gauss_newton_step_in_standard_errors(options_.huber_scale)
                                    : std::numeric_limits<double>::infinity();
    if (options_.verbose && std::isfinite(step_to_go))
      std::printf("fit %3d  Gauss-Newton step to go %.3g standard errors\n", s.iteration, step_to_go);
    char why[256];
    if (step_to_go < options_.step_tolerance) {
      std::snprintf(why, sizeof why,
                    "converged: the Gauss-Newton step still to go is %.3g < step_tolerance %.3g standard errors "
                    "(iteration %d)",
                    step_to_go, options_.step_tolerance, s.iteration);
      reason_ = why;
      if (options_.verbose) std::printf("fit: %s\n", why);
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    if (s.iteration == 0) return ceres::SOLVER_CONTINUE;
    double largest_change = 0;
    for (int k = 0; k < n_; ++k) largest_change = std::max(largest_change, std::abs(x_[k] - previous_[k]));
    std::copy(x_, x_ + n_, previous_);
    const double previous_cost = s.cost + s.cost_change;
    const double relative_decrease = previous_cost > 0 ? s.cost_change / previous_cost : 0.0;
    if (largest_change < options_.parameter_tolerance)
      std::snprintf(why, sizeof why,
                    "converged: largest relative parameter change %.3g < parameter_tolerance %.3g (iteration %d)",
                    largest_change, options_.parameter_tolerance, s.iteration);
    else if (relative_decrease < options_.cost_tolerance)
      std::snprintf(why, sizeof why, "converged: relative cost decrease %.3g < cost_tolerance %.3g (iteration %d)",
                    relative_decrease, options_.cost_tolerance, s.iteration);
    else
      return ceres::SOLVER_CONTINUE;
    reason_ = why;
    if (options_.verbose) std::printf("fit: %s\n", why);
    return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  const std::string& reason() const { return reason_; }
  int rejected_steps() const { return rejected_; }

 private:
  const double* x_;
  PlateMaterial base_;
  int n_;
  const MaterialFitOptions& options_;
  const BatchEvaluator& evaluator_;
  double previous_[max_parameters];
  std::string reason_;
  int rejected_ = 0, rejected_in_a_row_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

std::vector<double> predicted_forces(const PlateTest& test, const PlateCurve& curve) {
  std::vector<double> F(test.force.size());
  for (std::size_t i = 0; i < F.size(); ++i)
    F[i] = test.loading(i) ? curve.loading_force(test.approach[i]) : curve.unloading_force(test.approach[i]);
  return F;
}

J2Material initial_guess(const std::vector<PlateTest>& tests, double nu) {
  double log_E = 0, log_sigma = 0, hardening = 0;
  for (const auto& t : tests) {
    const double R = t.diameter / 2;
    // Fully plastic plate contact: F = 3 pi c^2 sigma R h, so sigma(h) = F/(3 pi c^2 R h)
    // against the representative strain 0.2 a/R, a^2 = c^2 R h.
    std::vector<double> strain, stress;
    for (std::size_t i = 0; i <= t.peak; ++i) {
      const double h = t.approach[i];
      if (h < 0.02 * t.diameter) continue;  // elastic–plastic transition: not yet Storåkers
      strain.push_back(0.2 * std::sqrt(storakers_c2 * R * h) / R);
      stress.push_back(t.force[i] / (3 * M_PI * storakers_c2 * R * h));
    }
    if (strain.size() < 3) {  // shallow test: take the deepest samples
      strain.clear(), stress.clear();
      for (std::size_t i = t.peak / 2; i <= t.peak; ++i) {
        strain.push_back(0.2 * std::sqrt(storakers_c2 * R * t.approach[i]) / R);
        stress.push_back(t.force[i] / (3 * M_PI * storakers_c2 * R * t.approach[i]));
      }
    }
    auto [sigma0, H] = fit_line(strain, stress);
    const double sigma_max = stress.back();
    if (!(sigma0 > 0.1 * sigma_max)) sigma0 = 0.1 * sigma_max;
    H = std::max(H, 0.0);
    // Residual approach: F^{2/3} is linear in h on Thornton–Ning unloading.
    std::vector<double> h_u, F23;
    for (std::size_t i = t.peak; i < t.force.size(); ++i)
      if (t.force[i] > 0.05 * t.F_max()) h_u.push_back(t.approach[i]), F23.push_back(std::cbrt(t.force[i] * t.force[i]));
    double h_r = 0.9 * t.h_max();
    if (h_u.size() >= 3) {
      const auto [c0, c1] = fit_line(h_u, F23);
      if (c1 > 0) h_r = std::clamp(-c0 / c1, 0.0, 0.99 * t.h_max());
    }
    const double a_max = std::sqrt(t.F_max() / (3 * M_PI * sigma_max));
    const double elastic_recovery_per_plate = 0.5 * (t.h_max() - h_r);
    const double E_star = 3 * t.F_max() / (4 * a_max * elastic_recovery_per_plate);
    log_E += std::log(E_star * (1 - nu * nu));
    log_sigma += std::log(sigma0);
    hardening += H;
  }
  const double n = static_cast<double>(tests.size());
  J2Material m;
  m.poisson_ratio = nu;
  m.youngs_modulus = std::exp(log_E / n);
  m.yield_stress = std::exp(log_sigma / n);
  m.hardening_modulus = std::max(hardening / n, 1e-3 * m.yield_stress);
  return m;
}

PlateMaterial initial_guess(const std::vector<PlateTest>& tests, const MaterialFitOptions& options) {
  PlateMaterial m = initial_guess(tests, options.poisson_ratio);
  m.model = options.model;
  if (options.model == MaterialModel::deshpande_fleck) {
    // The Hertz / Storåkers guess of E, sigma_y0, H is the J2 one (alpha -> 0
    // is J2 with the same Y); alpha from the start grid (1 without it: p_c =
    // 1.05 Y, between the dense and the foam-like granule).
    m.yield_surface_alpha = options.yield_surface_alpha > 0 ? options.yield_surface_alpha : 1.0;
    m.initial_relative_density = options.initial_relative_density;
  }
  return m;
}

namespace {

// Huber cost of the tests for one material (the objective Ceres minimises).
double huber_cost(const std::vector<PlateTest>& tests, const std::vector<PlateCurve>& curves, std::size_t first,
                  double huber_scale) {
  double cost = 0;
  for (std::size_t t = 0; t < tests.size(); ++t) {
    const auto F = predicted_forces(tests[t], curves[first + t]);
    for (std::size_t i = 0; i < F.size(); ++i) {
      const double r = std::abs(F[i] - tests[t].force[i]) / tests[t].noise[i];
      cost += r <= huber_scale ? 0.5 * r * r : huber_scale * (r - 0.5 * huber_scale);
    }
  }
  return cost;
}

// The robust cost of each candidate material over all tests, the candidates'
// FE runs in one batch (spread over the cores).
std::vector<double> candidate_costs(const std::vector<PlateTest>& tests, PlateTestModel& model,
                                    const std::vector<PlateMaterial>& candidates, double huber_scale) {
  std::vector<PlateRun> batch;
  for (const auto& m : candidates)
    for (const auto& t : tests) batch.push_back({m, t.diameter, t.h_max()});
  const auto curves = model.run(batch);
  std::vector<double> costs;
  for (std::size_t k = 0; k < candidates.size(); ++k)
    costs.push_back(huber_cost(tests, curves, k * tests.size(), huber_scale));
  return costs;
}

}  // namespace

namespace {

// The closed-form guess of sigma_y0 and H leans on the small-deformation
// plate solution (mean pressure 3 sigma at a/R -> 0); at h/D ~ 0.15 the mean
// pressure falls with a/R and hides the hardening (H comes out near zero).
// A 3 x 3 grid of FE runs around it (sigma_y0 x {0.7, 1, 1.4},
// H = sigma_y0 x {0.1, 1, 10}), one batch, picks the start of the local
// Levenberg-Marquardt search. The porous granule's alpha is not given by a
// closed form: each grid point at alpha 0.5 and 1.5 (p_c/Y = 2.1 and 0.75),
// unless the case sets the start. The guess itself comes first.
std::vector<PlateMaterial> start_grid(const PlateMaterial& guess, const MaterialFitOptions& options) {
  std::vector<double> alphas = {guess.yield_surface_alpha};
  if (guess.model == MaterialModel::deshpande_fleck && !(options.yield_surface_alpha > 0)) alphas = {0.5, 1.5};
  std::vector<PlateMaterial> candidates = {guess};
  for (const double alpha : alphas)
    for (const double fs : {0.7, 1.0, 1.4})
      for (const double fh : {0.1, 1.0, 10.0}) {
        PlateMaterial m = guess;
        m.yield_stress = fs * guess.yield_stress;
        m.hardening_modulus = fh * guess.yield_stress;
        m.yield_surface_alpha = alpha;
        candidates.push_back(m);
      }
  return candidates;
}

// The index of the lowest cost (the first of equals), a line per candidate.
std::size_t lowest_cost(const std::vector<PlateMaterial>& candidates, const std::vector<double>& costs, bool verbose) {
  std::size_t best = 0;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (verbose) {
      std::printf("start %zu  cost %.5e  E %.4e  sigma_y0 %.4e  H %.4e", k, costs[k], candidates[k].youngs_modulus,
                  candidates[k].yield_stress, candidates[k].hardening_modulus);
      if (candidates[k].model == MaterialModel::deshpande_fleck)
        std::printf("  alpha %.4g", candidates[k].yield_surface_alpha);
      std::printf("\n");
    }
    if (costs[k] < costs[best] || std::isnan(costs[best])) best = k;
  }
  std::fflush(stdout);
  return best;
}

}  // namespace

J2Material best_start_on_grid(const std::vector<PlateTest>& tests, PlateTestModel& model, const J2Material& guess,
                              const MaterialFitOptions& options) {
  const std::vector<PlateMaterial> candidates = start_grid(guess, options);
  return candidates[lowest_cost(candidates, candidate_costs(tests, model, candidates, options.huber_scale),
                                options.verbose)];
}

MaterialFitResult fit_material(const std::vector<PlateTest>& tests, PlateTestModel& model,
                               const MaterialFitOptions& options) {
  const PlateMaterial guess = initial_guess(tests, options);
  const PlateMaterial start =
      options.start_grid && options.fit_hardening ? best_start_on_grid(tests, model, guess, options) : guess;
  return fit_material(tests, model, start, options);
}

MaterialFitResult fit_material(const std::vector<PlateTest>& tests, PlateTestModel& model, const J2Material& start,
                               const MaterialFitOptions& options) {
  MaterialFitResult result;
  result.model = start.model;
  result.initial = start;
  const int n_parameters = parameter_count(start.model);
  const bool porous = start.model == MaterialModel::deshpande_fleck;
  // H > 0 in log space: a perfectly plastic granule shows up as H -> its lower bound.
  double x[max_parameters] = {std::log(start.youngs_modulus), std::log(start.yield_stress),
                              std::log(std::max(start.hardening_modulus, 1e-3 * start.yield_stress)),
                              porous ? std::log(start.yield_surface_alpha) : 0.0};
  std::vector<int> free = {0, 1}, fixed;
  if (options.fit_hardening) free.push_back(2); else fixed.push_back(2);
  if (porous) {
    if (options.fit_yield_surface_alpha) free.push_back(alpha_index); else fixed.push_back(alpha_index);
  }

  BatchEvaluator evaluator(tests, model, x, start, options, free);
  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = &evaluator;
  ceres::Problem problem(problem_options);
  for (std::size_t t = 0; t < tests.size(); ++t)
    problem.AddResidualBlock(new TestResiduals(tests[t], t, evaluator, free, options.log_step, n_parameters),
                             new ceres::HuberLoss(options.huber_scale), x);
  if (!fixed.empty()) problem.SetManifold(x, new ceres::SubsetManifold(n_parameters, fixed));
  // Wide physical bounds (Pa): they only keep a lost line search out of absurd
  // regions where the FE model cannot run. alpha: 1e-3 is J2 to (alpha/3)^2 ~
  // 1e-7; 50 within the fem's range (p_c = Y/3, a foam).
  const double lower[max_parameters] = {std::log(1e5), std::log(1e2), std::log(1e-3 * start.yield_stress),
                                        std::log(1e-3)};
  const double upper[max_parameters] = {std::log(1e13), std::log(1e10), std::log(1e12), std::log(50.0)};
  for (int k = 0; k < n_parameters; ++k) {
    problem.SetParameterLowerBound(x, k, lower[k]);
    problem.SetParameterUpperBound(x, k, upper[k]);
  }

  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = 1e-8;
  solver.parameter_tolerance = 1e-6;
  solver.num_threads = 1;  // parallelism lives in the model's batch
  // With bounds, Ceres' trust-region loop runs a projected Armijo line search
  // along every step, and that search evaluates the gradient: a whole Jacobian
  // batch of FE runs per step, accepted or rejected. The bounds above are
  // never active on a sane problem, so the line search buys nothing: off.
  solver.max_num_line_search_step_size_iterations = 0;
  Convergence convergence(x, start, options, evaluator);
  solver.callbacks.push_back(&convergence);
  solver.update_state_every_iteration = true;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.termination = convergence.reason().empty() ? summary.message : convergence.reason();
  result.converged = !convergence.reason().empty() || summary.termination_type == ceres::CONVERGENCE;
  result.iterations = static_cast<int>(summary.iterations.size());
  result.rejected_steps = convergence.rejected_steps();
  result.final_cost = summary.final_cost;
  result.material = material_of(x, start);
  result.free_parameters = static_cast<int>(free.size());

  // Covariance of ln(parameters) at the solution, scaled by the reduced
  // chi^2 when the residuals are larger than the noise estimate says.
  std::size_t samples = 0;
  for (const auto& t : tests) samples += t.force.size();
  result.samples = samples;
  const double dof = static_cast<double>(samples) - static_cast<double>(free.size());
  const double chi2_reduced = dof > 0 ? 2 * summary.final_cost / dof : 1.0;
  const auto compute_covariance = [&](std::vector<double>& cov) {
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::DENSE_SVD;
    cov_options.null_space_rank = 0;
    cov_options.min_reciprocal_condition_number = 1e-12;
    ceres::Covariance covariance(cov_options);
    std::vector<std::pair<const double*, const double*>> blocks = {{x, x}};
    cov.assign(static_cast<std::size_t>(n_parameters * n_parameters), 0.0);
    return covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(x, x, cov.data());
  };
  std::vector<double> cov;
  result.identifiable = compute_covariance(cov);
  // The porous granule's alpha acts through (alpha/3)^2 on the yield surface:
  // near J2 (alpha -> 0) the curves do not depend on it and the Jacobian loses
  // rank. Then alpha is the parameter the tests cannot determine: hold it and
  // give the others' errors at that alpha.
  bool alpha_held = false;
  if (!result.identifiable && porous && options.fit_yield_surface_alpha) {
    std::vector<int> held = fixed;
    held.push_back(alpha_index);
    problem.SetManifold(x, new ceres::SubsetManifold(n_parameters, held));
    alpha_held = compute_covariance(cov);
  }
  if (!result.identifiable)
    result.identifiability_note =
        alpha_held ? "yield_surface_alpha is not identifiable: the Jacobian is rank deficient in it at the solution "
                     "(the curves do not depend on alpha there, e.g. near J2); the other standard errors hold at "
                     "the fitted alpha"
                   : "the Jacobian is rank deficient at the solution: the tests do not determine every parameter "
                     "(e.g. hardening from shallow tests); fix one (fit_hardening = false) or add deeper tests";
  const bool have_covariance = result.identifiable || alpha_held;
  const double scale = std::max(1.0, chi2_reduced);
  for (int k = 0; k < n_parameters; ++k) {
    const bool is_free = std::find(free.begin(), free.end(), k) != free.end();
    FittedParameter p{parameter_names[k], parameter_units[k], parameter_value(start, k),
                      parameter_value(result.material, k), 0.0, is_free, true};
    if (is_free) {
      const double log_variance = scale * cov[static_cast<std::size_t>(k * n_parameters + k)];
      p.identifiable = have_covariance && !(alpha_held && k == alpha_index);
      p.standard_error = p.identifiable ? p.value * std::sqrt(log_variance) : std::numeric_limits<double>::infinity();
      // A parameter the tests do not fix to within a factor e (standard error
      // of its logarithm above 1: to first order SE > value) is not determined
      // by them either, whichever it is (a stand-in fit gave H = 3.67e5 +-
      // 8.76e5 Pa). Its standard error stays: it says how little is known.
      if (p.identifiable && log_variance > 1.0) {
        p.identifiable = false;
        if (result.identifiable) result.identifiability_note.clear();
        result.identifiable = false;
        char why[256];
        std::snprintf(why, sizeof why,
                      "%s%s is not identifiable: its standard error %.3g exceeds its value %.3g (the tests do not fix "
                      "it to within a factor e)",
                      result.identifiability_note.empty() ? "" : "; ", p.name.c_str(), p.standard_error, p.value);
        result.identifiability_note += why;
      }
    }
    result.parameters.push_back(p);
  }
  if (have_covariance) {
    const auto n = static_cast<std::size_t>(n_parameters);
    result.correlation.assign(n * n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        const double d = std::sqrt(cov[i * n + i] * cov[j * n + j]);
        result.correlation[i * n + j] = d > 0 ? cov[i * n + j] / d : (i == j ? 1.0 : 0.0);
      }
  }

  // Per-test residuals at the solution (one more batch, no Jacobian).
  evaluator.evaluate_at_solution();
  for (std::size_t t = 0; t < tests.size(); ++t) {
    const auto& F = evaluator.prediction(0, t);
    double s_rel = 0, s_scaled = 0;
    for (std::size_t i = 0; i < F.size(); ++i) {
      const double d = F[i] - tests[t].force[i];
      s_rel += d * d;
      s_scaled += d * d / (tests[t].noise[i] * tests[t].noise[i]);
    }
    const double n = static_cast<double>(F.size());
    result.residuals.push_back({tests[t].id, std::sqrt(s_rel / n) / tests[t].F_max(), std::sqrt(s_scaled / n)});
  }
  result.model_runs = evaluator.runs();
  return result;
}

double bayesian_information_criterion(const MaterialFitResult& fit) {
  return 2 * fit.final_cost + fit.free_parameters * std::log(static_cast<double>(fit.samples));
}

ModelComparison compare_models(const std::vector<PlateTest>& tests, PlateTestModel& model,
                               const MaterialFitOptions& options) {
  MaterialFitOptions o = options;
  o.model = MaterialModel::j2;
  const PlateMaterial guess = initial_guess(tests, o);
  return compare_models(tests, model, options,
                        o.start_grid && o.fit_hardening ? best_start_on_grid(tests, model, guess, o) : guess);
}

ModelComparison compare_models(const std::vector<PlateTest>& tests, PlateTestModel& model,
                               const MaterialFitOptions& options, const PlateMaterial& j2_start) {
  ModelComparison c;
  MaterialFitOptions o = options;
  o.model = MaterialModel::j2;
  if (o.verbose) std::printf("compare: fitting j2\n");
  PlateMaterial start = j2_start;
  start.model = MaterialModel::j2;
  c.j2 = fit_material(tests, model, start, o);
  // Two kinds of start for the porous fit, their costs in one batch, the fit
  // from the lowest: (a) the J2 fit's E, sigma_y0, H at alpha 0.5 and 1.5 (or
  // the case's alpha): alpha -> 0 is J2 with the same Y, so near-J2 data cost
  // few iterations from there; (b) the porous start grid around the
  // closed-form guess (start_grid, as fit.model = deshpande_fleck starts), for
  // porous data where J2 has mimicked the pressure-dependent softening by a
  // low yield stress. (Measured 2026-12-13 on the coarse greenbody-fem DF
  // curves of FemPorousRecovery, max_iterations 6: (a) won, cost 1.41e4
  // against 2.30e4; the closed-form sigma_y0 of porous data, 1.30 MPa for a
  // true 5 MPa, puts the whole grid too low.)
  o.model = MaterialModel::deshpande_fleck;
  PlateMaterial porous = c.j2.material;
  porous.model = MaterialModel::deshpande_fleck;
  porous.initial_relative_density = o.initial_relative_density;
  std::vector<PlateMaterial> candidates;
  for (const double alpha : o.yield_surface_alpha > 0 ? std::vector<double>{o.yield_surface_alpha}
                                                      : std::vector<double>{0.5, 1.5}) {
    porous.yield_surface_alpha = alpha;
    candidates.push_back(porous);
  }
  const std::size_t from_j2 = candidates.size();
  const PlateMaterial porous_guess = initial_guess(tests, o);
  for (const auto& m : o.start_grid && o.fit_hardening ? start_grid(porous_guess, o)
                                                       : std::vector<PlateMaterial>{porous_guess})
    candidates.push_back(m);
  if (o.verbose)
    std::printf("compare: deshpande_fleck starts: 0-%zu from the j2 fit, %zu-%zu the porous start grid\n", from_j2 - 1,
                from_j2, candidates.size() - 1);
  const std::vector<double> costs = candidate_costs(tests, model, candidates, o.huber_scale);
  const std::size_t best = lowest_cost(candidates, costs, o.verbose);
  const auto other_best = [&](std::size_t first, std::size_t last) {
    return *std::min_element(costs.begin() + static_cast<std::ptrdiff_t>(first),
                             costs.begin() + static_cast<std::ptrdiff_t>(last));
  };
  c.deshpande_fleck_start = best < from_j2 ? "the j2 fit" : "the porous start grid";
  if (o.verbose)
    std::printf("compare: fitting deshpande_fleck from %s at alpha %.4g (start cost %.6g; best start from %s: %.6g)\n",
                c.deshpande_fleck_start.c_str(), candidates[best].yield_surface_alpha, costs[best],
                best < from_j2 ? "the porous start grid" : "the j2 fit",
                best < from_j2 ? other_best(from_j2, candidates.size()) : other_best(0, from_j2));
  c.deshpande_fleck = fit_material(tests, model, candidates[best], o);
  c.bic_j2 = bayesian_information_criterion(c.j2);
  c.bic_deshpande_fleck = bayesian_information_criterion(c.deshpande_fleck);
  // Ties go to the simpler model.
  c.better = c.bic_deshpande_fleck < c.bic_j2 ? MaterialModel::deshpande_fleck : MaterialModel::j2;
  if (o.verbose)
    std::printf("compare: BIC j2 %.6g (cost %.6g, %d parameters), deshpande_fleck %.6g (cost %.6g, %d parameters), "
                "n = %zu: %s\n",
                c.bic_j2, c.j2.final_cost, c.j2.free_parameters, c.bic_deshpande_fleck, c.deshpande_fleck.final_cost,
                c.deshpande_fleck.free_parameters, c.j2.samples, model_name(c.better));
  if (!c.decisive())
    std::printf("compare: WARNING: the %s fit did not converge (%s): %s is better at this budget, but not decided; "
                "raise fit.max_iterations\n",
                model_name(c.better == MaterialModel::j2 ? MaterialModel::deshpande_fleck : MaterialModel::j2),
                (c.better == MaterialModel::j2 ? c.deshpande_fleck : c.j2).termination.c_str(), model_name(c.better));
  return c;
}

}  // namespace greenbody::calibrate
