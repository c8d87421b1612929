// Load program of AxisymmetricSolver: approach-controlled loading, unloading
// to zero force, reloading; adaptive steps with cutback.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "fem/output.h"
#include "fem/solver.h"

namespace greenbody::fem {

void AxisymmetricSolver::record(const std::string& phase) {
  CurvePoint c;
  c.h = h_accepted_;
  c.F = F_contact_;
  if (prm_.geometry.geometry == "cylinder") c.F = F_reaction_;
  c.a = contact_radius();
  c.phase = phase;
  c.dissipation = dissipation_;
  c.F_reaction = F_reaction_;
  c.max_penetration = max_penetration_;
  curve_.push_back(c);
  char line[240];
  std::snprintf(line, sizeof line, "  %-6s h/R = %.6f  F = %.6e N  a/R = %.5f  (reaction %.6e N)\n",
                phase.c_str(), c.h / prm_.geometry.radius, c.F, c.a / prm_.geometry.radius, c.F_reaction);
  log(line);
  summary_.h_max = std::max(summary_.h_max, c.h);
  summary_.F_max = std::max(summary_.F_max, c.F);
  summary_.a_max = std::max(summary_.a_max, c.a);
  if (c.a > 0) summary_.max_penetration_over_a = std::max(summary_.max_penetration_over_a, c.max_penetration / c.a);
  const unsigned int every = prm_.output.vtu_every;
  if (!prm_.output.directory.empty() && every > 0 && curve_.size() % every == 0)
    write_vtu(prm_.output.directory, vtu_count_++, c.h);
}

// Sub-steps from the accepted h to h_target. On failure the step is halved
// (cutback); more than max_cutbacks consecutive halvings throw SolverError.
// stop_at_zero_force (unloading): a step that loses contact entirely is
// refined until it brackets the zero-force point within 1e-4 h_max, and the
// program stops there (returns false = stopped early).
bool AxisymmetricSolver::advance_to(double h_target, const std::string& phase, bool stop_at_zero_force) {
  const double R = prm_.geometry.radius;
  const double h_tol = 1e-4 * std::max(prm_.loading.h_max_over_R * R, 1e-12);
  double dh = std::abs(h_target - h_accepted_);
  unsigned int cutbacks = 0;
  char line[400];
  while (std::abs(h_target - h_accepted_) > 1e-14 * R) {
    const double dir = h_target > h_accepted_ ? 1.0 : -1.0;
    const double remaining = std::abs(h_target - h_accepted_);
    const double step = std::min(dh, remaining);
    const double h = h_accepted_ + dir * step;
    std::snprintf(line, sizeof line, "  step %u (%s) h/R = %.6f -> %.6f\n", summary_.steps + 1, phase.c_str(),
                  h_accepted_ / R, h / R);
    log(line);
    const bool ok = solve_at(h);
    if (ok && stop_at_zero_force && F_contact_ <= 0.0 && h_accepted_ > 0.0) {
      if (step > h_tol) {  // overshot the point of separation: refine, not a failure
        reject();
        dh = 0.5 * step;
        continue;
      }
      summary_.newton_iterations += last_iterations_;
      ++summary_.steps;
      accept();
      return false;
    }
    if (ok) {
      summary_.newton_iterations += last_iterations_;
      ++summary_.steps;
      accept();
      cutbacks = 0;
      if (last_iterations_ <= 6) dh = std::min(1.5 * step, std::abs(h_target - h_accepted_) + step);
      continue;
    }
    reject();
    ++summary_.failed_steps;
    ++summary_.cutbacks;
    const double dh_min = 1e-6 * std::max(prm_.loading.h_max_over_R * R, std::abs(h_target));
    if (++cutbacks > prm_.loading.max_cutbacks || 0.5 * step < dh_min) {
      std::snprintf(line, sizeof line,
                    "fem: cannot advance the %s phase beyond h/R = %.6g: the step to h/R = %.6g failed "
                    "(Newton or return-map failure) after %u consecutive cutbacks (loading.max_cutbacks) or below the "
                    "minimum step 1e-6 h_max; "
                    "try a finer mesh, more loading.load_steps or a larger contact.penalty",
                    phase.c_str(), h_accepted_ / R, h / R, prm_.loading.max_cutbacks);
      throw SolverError(line);
    }
    dh = 0.5 * step;
    std::snprintf(line, sizeof line, "  cutback %u: step halved to dh/R = %.3e\n", cutbacks, dh / R);
    log(line);
  }
  return true;
}

void AxisymmetricSolver::run() {
  const auto t0 = std::chrono::steady_clock::now();
  const double R = prm_.geometry.radius;
  const auto& L = prm_.loading;
  if (!prm_.output.directory.empty()) std::filesystem::create_directories(prm_.output.directory);

  if (!L.h_values_over_R.empty()) {
    for (double hr : L.h_values_over_R) {
      advance_to(hr * R, "load", false);
      record("load");
    }
  } else {
    const double h_max = L.h_max_over_R * R;
    const unsigned int n = std::max(1u, L.load_steps);
    for (unsigned int k = 1; k <= n; ++k) {
      advance_to(h_max * k / n, "load", false);
      record("load");
    }
    if (L.unload) {
      for (unsigned int k = 1; k <= n; ++k) {
        const bool cont = advance_to(h_max * (n - k) / n, "unload", true);
        record("unload");
        if (!cont) break;
      }
      summary_.h_residual = h_accepted_;
      if (L.reload) {
        const double h0 = h_accepted_;
        for (unsigned int k = 1; k <= n; ++k) {
          advance_to(h0 + (h_max - h0) * k / n, "reload", false);
          record("reload");
        }
      }
    }
  }
  summary_.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!prm_.output.directory.empty()) {
    write_vtu(prm_.output.directory, vtu_count_++, h_accepted_);
    write_curve_csv(prm_.output.directory + "/curve.csv", curve_);
    write_summary_json(prm_.output.directory + "/summary.json", prm_, summary_);
  }
}

}  // namespace greenbody::fem
