#include "calibrate/law/law_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/csv.h"
#include "common/errors.h"

namespace greenbody::calibrate {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

std::string format(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

// One column of a run's virgin loading, y(x) with x = h/R, for samples with y > 0.
struct Samples {
  std::vector<double> ln_x, ln_y;
  std::vector<std::size_t> index;  // the samples' rows in the run
};

// The run's rows in `order` (h increasing), y > 0. min_log_slope > 0: a
// sample is kept only when the column grew by at least
// (x / x_kept)^min_log_slope since the last kept one (lagging_radius_slope).
Samples increasing_samples(const io::FeRun& run, const std::vector<std::size_t>& order,
                           const std::vector<double>& values, double scale, double min_log_slope) {
  Samples s;
  double x_previous = 0;
  for (const std::size_t i : order) {
    const double x = run.h_m[i] / run.radius_m;
    if (!(x > x_previous) || !(values[i] > 0)) continue;  // h = 0, repeated steps, no contact yet
    const double ln_x = std::log(x), ln_y = std::log(values[i] / scale);
    if (!s.ln_x.empty() && ln_y - s.ln_y.back() < min_log_slope * (ln_x - s.ln_x.back())) continue;  // lagging
    s.ln_x.push_back(ln_x);
    s.ln_y.push_back(ln_y);
    s.index.push_back(i);
    x_previous = x;
  }
  return s;
}

std::vector<std::size_t> rows_of(const io::FeRun& run, io::FePhase phase) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < run.h_m.size(); ++i)
    if (run.phase[i] == static_cast<int>(phase)) rows.push_back(i);
  return rows;
}

// Every virgin-loading sample with y > 0 (the force; the bonded radius, plateaus included).
Samples loading_samples(const io::FeRun& run, const std::vector<double>& values, double scale) {
  return increasing_samples(run, rows_of(run, io::FePhase::load), values, scale, 0);
}

// The FE contact radius (fem: the outermost zero of the gap along the surface)
// moves in steps of one surface quadrature point: the penalty acts at those
// points only, so the edge stays at the last penetrating one until the next
// penetrates (coarse mesh: plateaus of 0.03-0.06 R over several load steps,
// then a jump). A sample right after a jump has the edge at the point just
// reached, about where the continuum edge is; the samples of a plateau lag
// behind it. Physically a grows as h^{1/2} (Hertz and Storakers' fully plastic
// contact; Johnson 1985 eq. 4.23, Storakers et al. 1997), h^{3/4} in between
// where the elastic pressure is capped, so a sample that grew by less than
// h^{1/4} (half of the smallest physical exponent) since the last kept one is
// lagging and is left out: the law's a_L(h) runs through the steps' leading
// corners. On a smooth a(h) (the stand-in solver) every sample is kept. a_L
// is the DEM's contact radius (Mindlin k_t = 8 G* a, the bond's area for its
// energy); the pull-off is not read from it but from the FE's own bonded
// radius, plateaus included (Column::bonded_radius, build_law_tables).
constexpr double lagging_radius_slope = 0.25;

// The one selection of FE radii at the contact edge (fe_contact_edge_samples,
// law_fit.h), in increasing h: on loading a_L's samples (fe_loading), on every
// compressive phase the ones `check` compares. fem's radius is the outermost
// penetrating point: at or inside the continuum edge on unloading too,
// touching it just before the edge leaves that point. So unloading is the same
// staircase read in increasing h, whose first sample of each step is the last
// one before a step down. (Measured, medium mesh, held-out h_max/R 0.0119:
// 0.104 with these samples, 0.128 with the first after each step down, 0.130
// with all.)
Samples contact_edge_samples(const io::FeRun& run, io::FePhase phase) {
  std::vector<std::size_t> rows = rows_of(run, phase);
  if (phase == io::FePhase::unload) std::reverse(rows.begin(), rows.end());
  return increasing_samples(run, rows, run.a_m, run.radius_m, lagging_radius_slope);
}

// Log-log linear between samples; below the first, the small-h power law
// (`low_power`: Hertz); above the last, `high_power` (NaN: the last segment's).
double interpolate(const Samples& s, double x, double low_power,
                   double high_power = std::numeric_limits<double>::quiet_NaN()) {
  const double lx = std::log(x);
  const std::size_t n = s.ln_x.size();
  if (lx <= s.ln_x.front()) return std::exp(s.ln_y.front() + low_power * (lx - s.ln_x.front()));
  if (lx >= s.ln_x.back() && !std::isnan(high_power)) return std::exp(s.ln_y.back() + high_power * (lx - s.ln_x.back()));
  std::size_t k = std::upper_bound(s.ln_x.begin(), s.ln_x.end(), lx) - s.ln_x.begin();
  if (k >= n) k = n - 1;  // extrapolate along the last segment
  const double t = (lx - s.ln_x[k - 1]) / (s.ln_x[k] - s.ln_x[k - 1]);
  return std::exp(s.ln_y[k - 1] + t * (s.ln_y[k] - s.ln_y[k - 1]));
}

// radius: the contact edge of the continuum (the lagging FE radii left out,
// for the law's a_L); bonded_radius: the FE's own contact radius, every
// sample, plateaus included: the area the FE's cohesive zone bonds at h_max.
enum class Column { force, radius, bonded_radius };

// The column at x from the shallowest run that reaches x (finest load steps
// there), or the deepest run beyond them all.
double fe_loading(const std::vector<io::FeRun>& runs, double x, Column column, double force_scale) {
  for (std::size_t j = 0; j < runs.size(); ++j) {
    const io::FeRun& run = runs[j];
    if (run.h_max_over_R * (1 + 1e-12) < x && j + 1 < runs.size()) continue;
    const Samples s = column == Column::force    ? loading_samples(run, run.F_N, force_scale * run.radius_m * run.radius_m)
                      : column == Column::radius ? contact_edge_samples(run, io::FePhase::load)
                                                 : loading_samples(run, run.a_m, run.radius_m);
    if (s.ln_x.size() < 2) {
      if (j + 1 < runs.size()) continue;  // too few samples with contact: a deeper run has more
      throw io::InputError("FE run at h_max/R = " + format(run.h_max_over_R) + " has fewer than 2 loading samples with " +
                           (column == Column::force ? "F_N > 0" : "a_m > 0") +
                           ": refine the load steps (fem loading.load_steps) or the mesh");
    }
    // Hertz at small h: F ~ h^{3/2}, a ~ h^{1/2} (Johnson 1985, eqs. 4.22-4.23).
    if (column == Column::force) return interpolate(s, x, 1.5);
    // The radius: from the run whose kept samples reach x (its last ones may
    // lag, contact_edge_samples); beyond the deepest, a ~ h^{1/2} (Hertz and
    // Storakers alike; the last kept segment may be a jump of the edge).
    if (s.ln_x.back() < std::log(x) - 1e-12 && j + 1 < runs.size()) continue;
    return interpolate(s, x, 0.5, 0.5);
  }
  throw io::InputError("contact-law fit: no FE runs");
}

// Linear in ln(h_max) between the runs' values, held constant outside.
template <class Run, class Value>
double across(const std::vector<Run>& fits, double x, Value value) {
  if (x <= fits.front().h_max_over_R) return value(fits.front());
  if (x >= fits.back().h_max_over_R) return value(fits.back());
  std::size_t k = 1;
  while (fits[k].h_max_over_R < x) ++k;
  const double t = std::log(x / fits[k - 1].h_max_over_R) / std::log(fits[k].h_max_over_R / fits[k - 1].h_max_over_R);
  return value(fits[k - 1]) + t * (value(fits[k]) - value(fits[k - 1]));
}
double across_runs(const std::vector<UnloadingFit>& fits, double x, double (*value)(const UnloadingFit&)) {
  return across(fits, x, value);
}

// (F_max xi^n - F)/F_max with xi = (h - h_r)/(h_max - h_r), h_max - h_r = h_max e^{p0}, n = p1:
// the law's elastic unloading branch (dem/law/contact_law.h) against one FE sample.
struct UnloadingResidual {
  double h_over_h_max, F_over_F_max;
  template <class T>
  bool operator()(const T* p, T* r) const {
    const T recovery = exp(p[0]);
    const T xi = (T(h_over_h_max) - T(1.0)) / recovery + T(1.0);
    if (xi <= T(0.0)) r[0] = T(-F_over_F_max);
    else r[0] = exp(p[1] * log(xi)) - T(F_over_F_max);
    return true;
  }
};

// The same with h_r fixed (measured): only n = p[0] is fitted.
struct FixedResidualApproach {
  UnloadingResidual sample;
  double ln_recovery;
  template <class T>
  bool operator()(const T* n, T* r) const {
    const T p[2] = {T(ln_recovery), n[0]};
    return sample(p, r);
  }
};

// (a_ref xi^m - a)/a_ref, m = p[0]: the law's unloading contact radius against one FE sample.
struct RadiusResidual {
  double xi, a_over_a_ref;
  template <class T>
  bool operator()(const T* m, T* r) const {
    r[0] = exp(m[0] * T(std::log(xi))) - T(a_over_a_ref);
    return true;
  }
};
}  // namespace

std::vector<double> law_table_nodes(double x_min, double x_top, double x_end, int ppd) {
  if (!(x_min > 0 && x_top > x_min && ppd >= 1))
    throw io::InputError("contact-law table grid: need 0 < h_over_R_min < the deepest run's h_max/R, points_per_decade >= 1");
  const int below = static_cast<int>(std::ceil(std::log10(x_top / x_min) * ppd - 1e-9));
  const int above = x_end > x_top ? static_cast<int>(std::ceil(std::log10(x_end / x_top) * ppd - 1e-9)) : 0;
  std::vector<double> x;
  for (int i = -below; i <= above; ++i) x.push_back(x_top * std::pow(10.0, static_cast<double>(i) / ppd));
  return x;
}

std::vector<double> law_run_grid(double x_min, double x_top, int count, int ppd) {
  if (!(x_min > 0 && x_top >= x_min && count >= 1 && ppd >= 1))
    throw io::InputError("FE run grid: need 0 < h_max_over_R_min <= h_max_over_R_max and count >= 1");
  if (count == 1) return {x_top};
  const double steps = std::log10(x_top / x_min) * ppd;
  const int spacing = std::max(1, static_cast<int>(std::lround(steps / (count - 1))));
  std::vector<double> x;
  for (int j = count - 1; j >= 0; --j) x.push_back(x_top * std::pow(10.0, -static_cast<double>(j * spacing) / ppd));
  return x;
}

io::FeRun read_fe_run(const std::string& curve_csv, double radius_m, double h_max_over_R, const std::string& sha) {
  using io::ColumnSpec;
  const auto t = io::read_csv(curve_csv,
                              {ColumnSpec::real("h_m"), ColumnSpec::real("F_N"), ColumnSpec::real("a_m", config::Range::at_least(0)),
                               ColumnSpec::text("phase", {"load", "unload", "reload", "tension"})},
                              io::TrailingColumns::ignored);
  io::FeRun run;
  run.radius_m = radius_m;
  run.h_max_over_R = h_max_over_R;
  run.case_sha256 = sha;
  run.h_m = t.real("h_m");
  run.F_N = t.real("F_N");
  run.a_m = t.real("a_m");
  for (const auto& p : t.text("phase"))
    run.phase.push_back(p == "load" ? 0 : p == "unload" ? 1 : p == "reload" ? 2 : 3);
  std::size_t loads = 0;
  for (int p : run.phase) loads += p == 0;
  if (loads < 2) throw io::InputError(curve_csv + ": an FE pair run needs at least 2 loading rows, has " + std::to_string(loads));
  return run;
}

UnloadingFit fit_unloading(const io::FeRun& run, double contact_radius_max_over_R) {
  UnloadingFit fit;
  fit.h_max_over_R = run.h_max_over_R;
  // h_max, F_max: the last loading sample (fem unloads from there).
  std::size_t peak = 0;
  for (std::size_t i = 0; i < run.phase.size(); ++i)
    if (run.phase[i] == static_cast<int>(io::FePhase::load)) peak = i;
  const double h_max = run.h_m[peak], F_max = run.F_N[peak];
  std::vector<std::size_t> unload;
  for (std::size_t i = peak + 1; i < run.phase.size(); ++i)
    if (run.phase[i] == static_cast<int>(io::FePhase::unload)) unload.push_back(i);
  const std::string where = "FE run at h_max/R = " + format(run.h_max_over_R);
  if (!(F_max > 0) || !(h_max > 0)) throw io::InputError(where + ": no compressive force at h_max");
  if (unload.size() < 2)
    throw io::InputError(where + ": " + std::to_string(unload.size()) +
                         " unloading samples, the unloading fit needs at least 2 (fem loading.unload = true)");

  // h_r: fem stops the unloading where the force reaches zero, bracketed within
  // 1e-4 h_max (load_program.cpp), so a run that got there gives h_r directly
  // and only n is fitted; otherwise both, from h_r extrapolated from the last
  // two samples. n starts at Thornton–Ning's 3/2.
  const std::size_t l = unload.back(), k = unload[unload.size() - 2];
  const bool reached_zero = run.F_N[l] <= 1e-3 * F_max;
  double h_r = run.h_m[l];
  if (!reached_zero && run.F_N[k] > run.F_N[l])
    h_r = run.h_m[l] - run.F_N[l] * (run.h_m[k] - run.h_m[l]) / (run.F_N[k] - run.F_N[l]);
  const double lower = std::log(1e-6);
  double p[2] = {std::clamp(std::log(std::max(h_max - h_r, 1e-6 * h_max) / h_max), lower, 0.0), 1.5};

  ceres::Problem problem;
  int informative = 0;  // samples with F > 0: the zero-force end carries no slope
  for (std::size_t i : unload) {
    informative += run.F_N[i] > 1e-3 * F_max;
    const UnloadingResidual r{run.h_m[i] / h_max, std::max(run.F_N[i], 0.0) / F_max};
    if (reached_zero)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FixedResidualApproach, 1, 1>(
                                   new FixedResidualApproach{r, p[0]}),
                               nullptr, p + 1);
    else
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<UnloadingResidual, 1, 2>(new UnloadingResidual(r)),
                               nullptr, p);
  }
  if (!reached_zero) {
    problem.SetParameterLowerBound(p, 0, lower);
    problem.SetParameterUpperBound(p, 0, 0.0);  // h_r >= 0
  }
  double* n = p + (reached_zero ? 1 : 0);
  const int n_index = reached_zero ? 0 : 1;
  problem.SetParameterLowerBound(n, n_index, 1.0);  // n >= 1: finite stiffness at h_r (the DEM's stable step)
  problem.SetParameterUpperBound(n, n_index, 20.0);
  ceres::Solver::Options options;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const int N = static_cast<int>(unload.size());
  fit.samples = N;
  fit.rms = std::sqrt(2 * summary.final_cost / N);
  const double recovery = std::exp(p[0]);
  fit.residual_approach_over_R = run.h_max_over_R * (1 - recovery);
  fit.force_exponent = p[1];

  // Standard errors: the covariance scaled by the residual variance (the FE
  // curve is noise-free: what is left is the misfit of the power law), with
  // the informative samples' degrees of freedom; none left = not identifiable.
  // A measured h_r carries the bracketing error, uniform within 1e-4 h_max.
  fit.residual_approach_se = reached_zero ? 1e-4 * run.h_max_over_R / std::sqrt(3.0) : inf;
  fit.force_exponent_se = inf;
  const int dof = informative - (reached_zero ? 1 : 2);
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;
  ceres::Covariance covariance(cov_options);
  const double* block = reached_zero ? p + 1 : p;
  std::vector<std::pair<const double*, const double*>> blocks = {{block, block}};
  double C[4];
  if (dof > 0 && covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(block, block, C)) {
    const double s2 = 2 * summary.final_cost / dof;
    if (reached_zero) {
      if (std::isfinite(C[0])) fit.force_exponent_se = std::sqrt(std::max(C[0] * s2, 0.0));
    } else if (std::isfinite(C[0]) && std::isfinite(C[3])) {
      const double dhr = -run.h_max_over_R * recovery;  // d(h_r/R)/d p0
      fit.residual_approach_se = std::abs(dhr) * std::sqrt(std::max(C[0] * s2, 0.0));
      fit.force_exponent_se = std::sqrt(std::max(C[3] * s2, 0.0));
      fit.covariance_hr_n = dhr * C[1] * s2;
    }
  }

  // a = a_L(h_max) xi^m, as the DEM evaluates it (dem/law/tabulated_normal.h:
  // the table's loading radius at this h_max, the law's own h_r): m by least
  // squares of a itself on the FE's contact-edge unloading samples with F > 0,
  // i.e. the samples and the measure of the check's tangential_stiffness row
  // (law_check.cpp: RMS of a_law - a_FE over a_max), so the fit minimises what
  // is checked. Not ln(a/a_FE,max) over every sample: the FE's last loading
  // radius is a plateau below the continuum a_L(h_max), the plateau samples lag
  // the edge, and log space weighs the small radii near h_r most (medium mesh,
  // held-out h_max/R 0.0119: the unloading part of the row was 0.129 of a_max,
  // the row 0.104 > 0.10; now 0.098: bench/calibrate/README.md, 2026-12-13).
  const double a_ref = contact_radius_max_over_R * run.radius_m;
  std::vector<RadiusResidual> points;
  for (const std::size_t i : fe_contact_edge_samples(run, io::FePhase::unload)) {
    const double xi = (run.h_m[i] / h_max - 1) / recovery + 1;
    if (i > peak && run.F_N[i] > 0 && run.a_m[i] > 0 && xi > 0 && xi < 1)
      points.push_back({xi, run.a_m[i] / a_ref});
  }
  fit.radius_exponent_se = inf;  // Hertz's 1/2 kept, not identified, unless fitted below
  if (!points.empty() && a_ref > 0) {
    // Start: the log-space estimate on the same samples (exact on an exact power law).
    double Sll = 0, Sly = 0;
    for (const RadiusResidual& q : points) {
      const double lx = std::log(q.xi);
      Sll += lx * lx, Sly += lx * std::log(q.a_over_a_ref);
    }
    double m = std::clamp(Sly / Sll, 0.0, 20.0);
    ceres::Problem radius_problem;
    for (const RadiusResidual& q : points)
      radius_problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RadiusResidual, 1, 1>(new RadiusResidual(q)), nullptr, &m);
    radius_problem.SetParameterLowerBound(&m, 0, 0.0);  // the radius does not grow on unloading
    radius_problem.SetParameterUpperBound(&m, 0, 20.0);
    ceres::Solver::Summary radius_summary;
    ceres::Solve(options, &radius_problem, &radius_summary);
    fit.radius_exponent = m;
    fit.radius_exponent_fitted = true;
    // Standard error as for n: the covariance scaled by the misfit variance
    // (the staircase of the FE radius, the power law's own misfit).
    const int radius_dof = static_cast<int>(points.size()) - 1;
    ceres::Covariance radius_covariance(cov_options);
    std::vector<std::pair<const double*, const double*>> m_block = {{&m, &m}};
    double Cm = 0;
    if (radius_dof > 0 && radius_covariance.Compute(m_block, &radius_problem) &&
        radius_covariance.GetCovarianceBlock(&m, &m, &Cm) && std::isfinite(Cm))
      fit.radius_exponent_se = std::sqrt(std::max(Cm * 2 * radius_summary.final_cost / radius_dof, 0.0));
  }
  return fit;
}

double fe_contact_radius_over_R(const std::vector<io::FeRun>& runs, double x) {
  return fe_loading(runs, x, Column::radius, 1.0);
}

double fe_bonded_radius_over_R(const std::vector<io::FeRun>& runs, double x) {
  return fe_loading(runs, x, Column::bonded_radius, 1.0);
}

std::vector<std::size_t> fe_contact_edge_samples(const io::FeRun& run, io::FePhase phase) {
  if (phase == io::FePhase::tension) return {};
  std::vector<std::size_t> kept = contact_edge_samples(run, phase).index;
  std::sort(kept.begin(), kept.end());
  return kept;
}

io::LawTables build_law_tables(const std::vector<io::FeRun>& runs, const std::vector<UnloadingFit>& fits,
                               const LawFitOptions& o) {
  if (runs.empty() || runs.size() != fits.size()) throw io::InputError("contact-law fit: no FE runs to build tables from");
  io::LawTables t;
  t.reference_stress_Pa = o.reference_stress_Pa;
  t.reference_radius_m = o.radius_m;
  t.youngs_modulus_Pa = o.youngs_modulus_Pa;
  t.poisson_ratio = o.poisson_ratio;
  t.interpolation = "loglog-linear";
  t.h_over_R = law_table_nodes(o.h_over_R_min, runs.back().h_max_over_R,
                               std::max(o.h_over_R_end, runs.back().h_max_over_R), o.points_per_decade);
  for (double x : t.h_over_R) {
    double F = fe_loading(runs, x, Column::force, o.reference_stress_Pa);
    double a = fe_loading(runs, x, Column::radius, 1.0);
    // The DEM needs F_L strictly increasing and a_L non-decreasing (the lagging
    // FE radii are left out, contact_edge_samples; hold a_L where it would still dip).
    if (!t.loading_force.empty()) {
      F = std::max(F, t.loading_force.back() * (1 + 1e-12));
      a = std::max(a, t.loading_contact_radius.back());
    }
    t.loading_force.push_back(F);
    t.loading_contact_radius.push_back(a);
    const double ratio = across_runs(fits, x, [](const UnloadingFit& f) {
      return 1 - f.residual_approach_over_R / f.h_max_over_R;  // elastic recovery (h_max - h_r)/h_max
    });
    t.residual_approach.push_back(std::max(0.0, x * (1 - ratio)));
    t.unloading_force_exponent.push_back(across_runs(fits, x, [](const UnloadingFit& f) { return f.force_exponent; }));
    t.unloading_radius_exponent.push_back(across_runs(fits, x, [](const UnloadingFit& f) { return f.radius_exponent; }));
    const double area_over_R2 = M_PI * a * a;
    double strength = o.bond_strength_Pa, energy = o.bond_energy_J_per_m2, bonded_area_over_R2 = area_over_R2;
    if (!o.bond_at_runs.empty()) {
      // F_b = sigma_eff pi a_FE(h_max)^2: the FE bonds the area it had in
      // contact at h_max, whose radius moves in steps of one surface
      // quadrature point (lagging_radius_slope), so F_b,FE jumps with it while
      // F_b,FE/(pi a_FE^2) is smooth in ln h_max (medium mesh: 1.63 -> 1.55
      // MPa over h_max/R 0.009-0.5, within 1 % of a smooth trend; F_b/h_max
      // scatters by +-25 %; with a_L instead the held-out pull-off was 10-16 %
      // off: bench/calibrate/README.md). At a run's node the area is that
      // run's own, so the law's pull-off is the FE's there.
      strength = across(o.bond_at_runs, x, [](const BondAtRun& b) { return b.strength_Pa; });
      energy = across(o.bond_at_runs, x, [](const BondAtRun& b) { return b.energy_J_per_m2; });
      const double a_b = fe_loading(runs, x, Column::bonded_radius, 1.0);
      bonded_area_over_R2 = M_PI * a_b * a_b;
    }
    t.pull_off_force.push_back(strength * bonded_area_over_R2 / o.reference_stress_Pa);
    t.bond_energy_J_per_m2.push_back(energy);
    t.tangential_bond_force.push_back(o.tangential_bond_strength_Pa * area_over_R2 / o.reference_stress_Pa);
  }
  return t;
}

}  // namespace greenbody::calibrate
