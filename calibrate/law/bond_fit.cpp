#include "calibrate/law/bond_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "calibrate/cli/fem_options.h"
#include "calibrate/fem_runner.h"
#include "calibrate/law_check.h"
#include "common/errors.h"

namespace greenbody::calibrate {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr int tension = static_cast<int>(io::FePhase::tension);
}  // namespace

double fe_pull_off_force(const io::FeRun& run) {
  double T = 0;
  for (std::size_t i = 0; i < run.F_N.size(); ++i)
    if (run.phase[i] == tension) T = std::max(T, -run.F_N[i]);
  return T;
}

double fe_work_of_separation(const io::FeRun& run) {
  double W = 0;
  for (std::size_t i = 1; i < run.F_N.size(); ++i)
    if (run.phase[i] == tension)
      W += 0.5 * (std::max(-run.F_N[i - 1], 0.0) + std::max(-run.F_N[i], 0.0)) * (run.h_m[i - 1] - run.h_m[i]);
  return W;
}

// ------------------------------------------------------------------ 1. inverse FE
namespace {

// x = (ln sigma_b, ln G_b). The FE pull-off forces at x and, for a Jacobian,
// at x + step e_j for the columns asked for, in one batch; the last batch is
// kept, so Ceres' residual-and-Jacobian call at an accepted point reuses it
// (fem_runner's cache makes a repeated run free as well).
class PullOffBatch {
 public:
  PullOffBatch(const PullOffModel& model, double step) : model_(model), step_(step) {}
  // columns: which of the two derivatives to difference.
  void evaluate(const double* x, const std::vector<int>& columns) {
    std::vector<BondParameters> points = {{std::exp(x[0]), std::exp(x[1])}};
    for (int j : columns) {
      double y[2] = {x[0], x[1]};
      y[j] += step_;
      points.push_back({std::exp(y[0]), std::exp(y[1])});
    }
    forces_ = model_(points);
    columns_ = columns;
    evaluations_ += static_cast<int>(points.size());
  }
  const std::vector<double>& at_point() const { return forces_[0]; }
  // dF_t/dx_j by forward difference, 0 for a column not differenced.
  double derivative(std::size_t test, int j) const {
    for (std::size_t k = 0; k < columns_.size(); ++k)
      if (columns_[k] == j) return (forces_[1 + k][test] - forces_[0][test]) / step_;
    return 0.0;
  }
  int evaluations() const { return evaluations_; }

 private:
  const PullOffModel& model_;
  double step_;
  std::vector<std::vector<double>> forces_;
  std::vector<int> columns_;
  int evaluations_ = 0;
};

// One residual per test, F_FE/F_test - 1: the tests scatter by a relative
// amount (granule_tests/README.md: 5 %), so relative residuals carry equal weight.
class PullOffResiduals : public ceres::CostFunction {
 public:
  PullOffResiduals(const std::vector<PullOffTest>& tests, PullOffBatch& batch, std::vector<int> columns)
      : tests_(tests), batch_(batch), columns_(std::move(columns)) {
    set_num_residuals(static_cast<int>(tests.size()));
    mutable_parameter_block_sizes()->push_back(2);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    batch_.evaluate(x[0], jacobians && jacobians[0] ? columns_ : std::vector<int>{});
    const auto& F = batch_.at_point();
    for (std::size_t t = 0; t < tests_.size(); ++t) {
      if (!(F[t] > 0)) return false;  // no pull-off (bond failed to form): Ceres steps back
      residuals[t] = F[t] / tests_[t].force - 1;
      if (jacobians && jacobians[0])
        for (int j = 0; j < 2; ++j) jacobians[0][2 * t + j] = batch_.derivative(t, j) / tests_[t].force;
    }
    return true;
  }

 private:
  const std::vector<PullOffTest>& tests_;
  PullOffBatch& batch_;
  std::vector<int> columns_;
};

// Progress line per iteration, and the stop: at an accepted point (Ceres has
// just evaluated its Jacobian, so the batch holds it) the Gauss-Newton step
// still to go, in standard errors of the free parameters (residual variance
// from the fit: 2 cost/(n - free)), below step_tolerance ends the fit. The
// step is sqrt(g^T (J^T J)^-1 g / s^2), the Newton decrement (Nocedal &
// Wright 2006, sec. 10.3); Ceres' parameter_tolerance alone took one more
// candidate batch (4 bonded runs) to confirm a sigma_b that moved 0.9 % at an
// SE of 7 % (bench/calibrate/README.md).
class BondIterations : public ceres::IterationCallback {
 public:
  BondIterations(const double* x, const PullOffBatch& batch, const std::vector<PullOffTest>& tests,
                 const std::vector<int>& free, const FeBondFitOptions& o)
      : x_(x), batch_(batch), tests_(tests), free_(free), o_(o) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const bool at_point = s.iteration == 0 || s.step_is_successful;
    const double step = at_point ? step_to_go() : inf;
    if (o_.verbose) {
      char to_go[64] = "";
      if (std::isfinite(step)) std::snprintf(to_go, sizeof to_go, "  step to go %.3g SE", step);
      std::printf("bond fit %3d  cost %11.5e  sigma_b %10.4e Pa  G_b %10.4e J/m^2  FE runs %4d  %7.1f s%s%s\n",
                  s.iteration, s.cost, std::exp(x_[0]), std::exp(x_[1]), batch_.evaluations(), t, to_go,
                  at_point ? "" : "  (step rejected)");
      std::fflush(stdout);
    }
    if (!(step < o_.step_tolerance)) return ceres::SOLVER_CONTINUE;
    char why[160];
    std::snprintf(why, sizeof why,
                  "converged: the Gauss-Newton step still to go is %.3g < step_tolerance %.3g standard errors "
                  "(iteration %d)", step, o_.step_tolerance, s.iteration);
    reason_ = why;
    if (o_.verbose) std::printf("bond fit: %s\n", reason_.c_str());
    return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  const std::string& reason() const { return reason_; }

 private:
  double step_to_go() const {
    const std::size_t nf = free_.size(), n = tests_.size();
    if (n <= nf) return inf;
    double JtJ[2][2] = {{0, 0}, {0, 0}}, g[2] = {0, 0}, ss = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double r = batch_.at_point()[k] / tests_[k].force - 1;
      ss += r * r;
      for (std::size_t a = 0; a < nf; ++a) {
        const double Ja = batch_.derivative(k, free_[a]) / tests_[k].force;
        g[a] += Ja * r;
        for (std::size_t b = 0; b < nf; ++b) JtJ[a][b] += Ja * batch_.derivative(k, free_[b]) / tests_[k].force;
      }
    }
    const double s2 = ss / static_cast<double>(n - nf);
    double gAg = 0;  // g^T (J^T J)^-1 g, 1 x 1 or 2 x 2
    if (nf == 1) {
      if (!(JtJ[0][0] > 0)) return inf;
      gAg = g[0] * g[0] / JtJ[0][0];
    } else {
      const double det = JtJ[0][0] * JtJ[1][1] - JtJ[0][1] * JtJ[1][0];
      if (!(det > 0)) return inf;
      gAg = (JtJ[1][1] * g[0] * g[0] - 2 * JtJ[0][1] * g[0] * g[1] + JtJ[0][0] * g[1] * g[1]) / det;
    }
    return s2 > 0 ? std::sqrt(std::max(gAg, 0.0) / s2) : inf;
  }

  const double* x_;
  const PullOffBatch& batch_;
  const std::vector<PullOffTest>& tests_;
  const std::vector<int>& free_;
  const FeBondFitOptions& o_;
  std::string reason_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Least squares in x, the columns `free` free (the others held by a subset manifold).
ceres::Solver::Summary solve(const std::vector<PullOffTest>& tests, PullOffBatch& batch, double* x,
                             const std::vector<int>& free, const FeBondFitOptions& o, std::string& termination) {
  ceres::Problem problem;
  problem.AddResidualBlock(new PullOffResiduals(tests, batch, free), nullptr, x);
  if (free.size() == 1) problem.SetManifold(x, new ceres::SubsetManifold(2, {1 - free[0]}));
  // sigma_b and G_b within 6 decades of the start: the FE runs diverge far outside.
  for (int j = 0; j < 2; ++j) {
    problem.SetParameterLowerBound(x, j, x[j] - std::log(1e3));
    problem.SetParameterUpperBound(x, j, x[j] + std::log(1e3));
  }
  ceres::Solver::Options options;
  options.max_num_iterations = o.max_iterations;
  options.function_tolerance = 1e-8;
  options.parameter_tolerance = 1e-4;  // 0.01 % in sigma_b: far below the test scatter
  options.num_threads = 1;             // the parallelism lives in the FE batch
  options.logging_type = ceres::SILENT;
  options.update_state_every_iteration = true;
  // The bounds are never active on a sane problem, but with them Ceres runs a
  // projected line search that evaluates a whole Jacobian batch of FE runs on
  // every step (see material_fit.cpp): off.
  options.max_num_line_search_step_size_iterations = 0;
  BondIterations iterations(x, batch, tests, free, o);
  options.callbacks.push_back(&iterations);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  termination = iterations.reason().empty() ? summary.message : iterations.reason();
  return summary;
}

// Covariance of x (both parameters free) at x, DENSE_SVD: false when the
// Jacobian is rank deficient (the tests do not determine both).
bool joint_covariance(const std::vector<PullOffTest>& tests, PullOffBatch& batch, double* x, double C[4]) {
  ceres::Problem problem;
  problem.AddResidualBlock(new PullOffResiduals(tests, batch, {0, 1}), nullptr, x);
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = 0;
  cov_options.min_reciprocal_condition_number = 1e-10;
  ceres::Covariance covariance(cov_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{x, x}};
  return covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(x, x, C);
}
}  // namespace

FeBondFit identify_fe_bond(const std::vector<PullOffTest>& tests, const PullOffModel& model,
                           const FeBondFitOptions& o) {
  if (tests.empty()) throw io::InputError("bond fit: no pull-off tests");
  if (!(o.start.strength_Pa > 0 && o.start.energy_J_per_m2 > 0))
    throw io::InputError("bond fit: the start needs strength > 0 and separation energy > 0 (fem's cohesive law)");
  FeBondFit fit;
  PullOffBatch batch(model, o.relative_step);
  double x[2] = {std::log(o.start.strength_Pa), std::log(o.start.energy_J_per_m2)};
  std::string termination;
  const auto summary = solve(tests, batch, x, {0}, o, termination);
  if (summary.termination_type == ceres::FAILURE || !summary.IsSolutionUsable())
    throw io::InputError("bond fit: the bonded FE pair runs gave no pull-off force at sigma_b = " +
                         std::to_string(o.start.strength_Pa) + " Pa (" + summary.message + ")");
  fit.iterations = static_cast<int>(summary.iterations.size());
  fit.termination = termination;
  const double n = static_cast<double>(tests.size());

  // Is G_b resolved? The joint covariance at the sigma_b solution, scaled by
  // the residual variance (the test scatter is not given: estimated from the fit).
  double C[4] = {inf, 0, 0, inf};
  const double dof2 = n - 2;
  const bool rank_ok = dof2 > 0 && joint_covariance(tests, batch, x, C);
  const double s2_joint = dof2 > 0 ? 2 * summary.final_cost / dof2 : inf;
  fit.energy_relative_se_joint = rank_ok ? std::sqrt(std::max(C[3] * s2_joint, 0.0)) : inf;
  fit.correlation = rank_ok && C[0] > 0 && C[3] > 0 ? C[1] / std::sqrt(C[0] * C[3]) : 0.0;
  ceres::Solver::Summary final_summary = summary;
  if (rank_ok && fit.energy_relative_se_joint < o.resolve_energy_below) {
    final_summary = solve(tests, batch, x, {0, 1}, o, termination);
    fit.iterations += static_cast<int>(final_summary.iterations.size());
    fit.termination = termination;
    fit.energy_fitted = true;
    if (!joint_covariance(tests, batch, x, C)) C[0] = C[3] = inf;  // (should not happen: it was resolved)
    const double s2 = 2 * final_summary.final_cost / dof2;
    fit.strength_se = std::exp(x[0]) * std::sqrt(std::max(C[0] * s2, 0.0));
    fit.energy_se = std::exp(x[1]) * std::sqrt(std::max(C[3] * s2, 0.0));
    fit.energy_note = "G_b fitted with sigma_b (relative SE " + std::to_string(fit.energy_relative_se_joint) +
                      " at the sigma_b-only solution, below " + std::to_string(o.resolve_energy_below) + ")";
  } else {
    fit.energy_se = inf;
    fit.energy_note = dof2 <= 0 ? "G_b not identifiable: " + std::to_string(tests.size()) +
                                      " pull-off tests cannot resolve sigma_b and G_b together; kept from the case"
                      : rank_ok ? "G_b not identifiable from these tests (relative SE " +
                                    std::to_string(fit.energy_relative_se_joint) + ", correlation with sigma_b " +
                                    std::to_string(fit.correlation) + "): kept from the case"
                              : "G_b not identifiable from these tests (the joint Jacobian is rank deficient: the "
                                "pull-off forces do not depend on G_b independently of sigma_b): kept from the case";
    // sigma_b's SE with G_b held: the 1-parameter covariance, dJ/d ln sigma_b.
    batch.evaluate(x, {0});
    double JtJ = 0;
    for (std::size_t t = 0; t < tests.size(); ++t) JtJ += std::pow(batch.derivative(t, 0) / tests[t].force, 2);
    const double s2 = n > 1 ? 2 * summary.final_cost / (n - 1) : inf;
    fit.strength_se = JtJ > 0 ? std::exp(x[0]) * std::sqrt(s2 / JtJ) : inf;
  }
  fit.strength_Pa = std::exp(x[0]);
  fit.energy_J_per_m2 = std::exp(x[1]);
  batch.evaluate(x, {});
  fit.predicted = batch.at_point();
  double ss = 0;
  for (std::size_t t = 0; t < tests.size(); ++t) ss += std::pow(fit.predicted[t] / tests[t].force - 1, 2);
  fit.rms_relative = std::sqrt(ss / n);
  return fit;
}

BondStrengthFit closed_form_bond_start(const std::vector<PullOffTest>& tests, const io::FeRun& loading) {
  const std::vector<io::FeRun> runs = {loading};
  return fit_bond_strength(tests, [&](double D, double h_max) {
    const double R = D / 2;
    if (h_max / R > loading.h_max_over_R * (1 + 1e-9))
      throw io::InputError("bond fit start: a pull-off test at h_max/R = " + format_real(h_max / R) +
                           " lies beyond the FE loading run (h_max/R = " + format_real(loading.h_max_over_R) + ")");
    return R * fe_contact_radius_over_R(runs, h_max / R);
  });
}

std::vector<std::string> fem_bond_overrides(const BondParameters& b, int tension_steps) {
  if (!(b.strength_Pa > 0)) return {};
  return {"bond.strength_Pa=" + format_real(b.strength_Pa),
          "bond.separation_energy_J_m2=" + format_real(b.energy_J_per_m2),
          "bond.tension_steps=" + std::to_string(tension_steps)};
}

PullOffModel fem_pull_off_model(FemRunner& runner, const std::vector<PullOffTest>& tests,
                                const std::vector<std::string>& base, int tension_steps) {
  return [&runner, tests, base, tension_steps](const std::vector<BondParameters>& points) {
    // One FE run per distinct (point, diameter, h_max): repeated tests share it.
    std::vector<std::vector<std::string>> jobs;
    std::map<std::vector<std::string>, std::size_t> index;
    std::vector<std::vector<std::size_t>> job_of(points.size());
    for (std::size_t p = 0; p < points.size(); ++p)
      for (const auto& t : tests) {
        std::vector<std::string> job = base;
        const double R = t.diameter / 2;
        job.insert(job.end(), {"contact.kind=granule_pair", "contact.friction=0", "geometry.radius_m=" + format_real(R),
                               "loading.h_max_over_R=" + format_real(t.h_max / R), "loading.unload=true"});
        const auto bond = fem_bond_overrides(points[p], tension_steps);
        job.insert(job.end(), bond.begin(), bond.end());
        const auto [it, fresh] = index.emplace(job, jobs.size());
        if (fresh) jobs.push_back(job);
        job_of[p].push_back(it->second);
      }
    const auto dirs = runner.run(jobs);
    std::vector<double> pull_off(jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j)
      pull_off[j] = fe_pull_off_force(read_fe_run((dirs[j] / "curve.csv").string(), 1.0, 1.0, ""));
    std::vector<std::vector<double>> F(points.size());
    for (std::size_t p = 0; p < points.size(); ++p)
      for (std::size_t j : job_of[p]) F[p].push_back(pull_off[j]);
    return F;
  };
}

// ------------------------------------------------------------------ 2. the law's bond
namespace {
// The law's tension at the run's tension samples, with the run's pull-off
// fixed (sigma_eff over the FE's bonded area: the law's F_b is the FE's) and
// G_eff = exp(p[0]) on every table node (only the run's own node, h_max, is
// read by the law for this run).
struct LawTension {
  const std::vector<io::FeRun>& runs;
  const std::vector<UnloadingFit>& fits;
  const LawFitOptions& options;
  const io::FeRun& run;
  std::vector<std::size_t> samples;  // the run's tension samples
  double pull_off_FE = 0;
  double strength_Pa = 0;            // F_b,FE / (pi a_FE(h_max)^2)

  io::LawTables tables(const double* ln_energy) const {
    LawFitOptions o = options;
    o.bond_at_runs = {{run.h_max_over_R, strength_Pa, std::exp(ln_energy[0])}};
    return build_law_tables(runs, fits, o);
  }
  bool operator()(const double* p, double* r) const {
    const auto F = law_forces(tables(p), run);
    for (std::size_t k = 0; k < samples.size(); ++k) r[k] = (F[samples[k]] - run.F_N[samples[k]]) / pull_off_FE;
    return true;
  }
};
}  // namespace

std::vector<LawBondFit> fit_law_bond(const std::vector<io::FeRun>& runs, const std::vector<UnloadingFit>& fits,
                                     const LawFitOptions& options) {
  std::vector<LawBondFit> result;
  for (const io::FeRun& run : runs) {
    LawTension model{runs, fits, options, run, {}, fe_pull_off_force(run), 0.0};
    for (std::size_t i = 0; i < run.phase.size(); ++i)
      if (run.phase[i] == tension) model.samples.push_back(i);
    if (model.samples.empty() || !(model.pull_off_FE > 0)) continue;
    // The pull-off is the bond's defining quantity (the 5 % and the
    // DEM's bond failure hinge on it) and the law's envelope peaks at F_b
    // exactly (make_bond_envelope), so F_b is the FE's, not a compromise with
    // the tension branch: a two-parameter fit of peak and branch left every
    // run 2-4 % low (the bilinear envelope cannot follow the FE's curved
    // softening), a bias that the held-out runs inherited. Only G_eff is fitted.
    const double a_b = run.radius_m * fe_bonded_radius_over_R(runs, run.h_max_over_R);
    model.strength_Pa = model.pull_off_FE / (M_PI * a_b * a_b);

    // Start: the law envelope's work F_b s_fail / 2 = G_eff pi a_L^2 (dem/law/contact.h).
    const double a = run.radius_m * fe_contact_radius_over_R(runs, run.h_max_over_R);
    const double area = M_PI * a * a;
    LawBondFit b;
    b.h_max_over_R = run.h_max_over_R;
    b.fe_pull_off_N = model.pull_off_FE;
    b.fe_work_J = fe_work_of_separation(run);
    double p[1] = {std::log(std::max(b.fe_work_J, 1e-30) / area)};

    ceres::Problem problem;
    problem.AddResidualBlock(new ceres::NumericDiffCostFunction<LawTension, ceres::CENTRAL, ceres::DYNAMIC, 1>(
                                 new LawTension(model), ceres::TAKE_OWNERSHIP, static_cast<int>(model.samples.size())),
                             nullptr, p);
    // G_eff within a decade of the energy closed form: below it the law's
    // softening is clamped at 2 s_peak and the energy has no effect.
    problem.SetParameterLowerBound(p, 0, p[0] - std::log(10.0));
    problem.SetParameterUpperBound(p, 0, p[0] + std::log(10.0));
    ceres::Solver::Options so;
    so.max_num_iterations = 50;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);

    b.bond = {run.h_max_over_R, model.strength_Pa, std::exp(p[0])};
    const io::LawTables t = model.tables(p);
    const LawBondResponse law = law_bond_response(t, run);
    b.law_pull_off_N = law.pull_off_N;
    b.law_work_J = law.work_J;
    const auto F = law_forces(t, run);
    double ss = 0;
    for (std::size_t i : model.samples) ss += std::pow((F[i] - run.F_N[i]) / model.pull_off_FE, 2);
    b.tension_rms = std::sqrt(ss / static_cast<double>(model.samples.size()));
    result.push_back(b);
  }
  return result;
}

}  // namespace greenbody::calibrate
