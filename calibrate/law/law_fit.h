#pragma once
// The contact-law fit (DESIGN.md, calibrate 2): FE two-granule runs over a grid
// of h_max/R in, the tables of the tabulated law (dem/law/tabulated_normal.h)
// out. What is fitted is what the DEM simulates: the tables are evaluated
// through dem::ContactLaw (check_law) against every FE curve.
//
//  * loading F_L(h), a_L(h): the FE virgin-loading samples themselves,
//    interpolated log-log at each table node from the shallowest run that
//    reaches it (the finest load steps there), Hertz (F ~ h^1.5, a ~ h^0.5)
//    below the first load step, the last segment's power law beyond the
//    deepest run; a_L without the FE radii that lag behind the contact edge
//    (it moves from one surface quadrature point to the next: law_fit.cpp);
//  * per run, the elastic unloading F = F_max xi^n, xi = (h - h_r)/(h_max - h_r):
//    h_r and n by Ceres least squares on the FE unloading curve, standard
//    errors from ceres::Covariance; the radius exponent of a = a_L(h_max) xi^m
//    (the DEM's unloading radius) by least squares of a on the FE's
//    contact-edge unloading samples (what the check compares);
//  * across h_max: the recovery ratio (h_max - h_r)/h_max and the exponents
//    linear in ln h_max between runs (the runs sit on table nodes, so the law
//    reproduces each run's fit exactly), held constant outside the runs;
//  * bond: F_b = sigma_b pi a_L(h_max)^2, work G_b per unit area, tangential
//    tau_b pi a_L^2 (the strength-controlled bond of Olsson & Larsson 2015, sec. 4);
//    with bonded FE runs (bond_at_runs, calibrate/law/bond_fit.h) F_b =
//    sigma_eff pi a_FE(h_max)^2 on the FE's own bonded radius (every FE
//    sample, fe_bonded_radius_over_R) with sigma_eff = F_b,FE/(pi a_FE^2) per
//    run, so the law's pull-off is the FE's at every fitted run; G_eff per
//    run from the tension branch.
#include <string>
#include <vector>

#include "common/law_file.h"

namespace greenbody::calibrate {

// Table nodes x_i = x_top 10^((i - i_top)/points_per_decade): uniform in ln x
// (as the DEM's O(1) lookup needs), x_top exactly a node, from <= x_min to >= x_end.
std::vector<double> law_table_nodes(double x_min, double x_top, double x_end, int points_per_decade);
// `count` h_max/R values on those nodes, log-spaced from about x_min up to x_top (exactly).
std::vector<double> law_run_grid(double x_min, double x_top, int count, int points_per_decade);

// Reads a fem curve.csv (h_m,F_N,a_m,phase, further columns ignored) as an FE run.
io::FeRun read_fe_run(const std::string& curve_csv, double radius_m, double h_max_over_R,
                      const std::string& case_sha256);

struct UnloadingFit {
  double h_max_over_R = 0;
  double residual_approach_over_R = 0, force_exponent = 1.5, radius_exponent = 0.5;
  // Standard errors (+inf: not identifiable) and the covariance of (h_r/R, n).
  double residual_approach_se = 0, force_exponent_se = 0, covariance_hr_n = 0, radius_exponent_se = 0;
  bool radius_exponent_fitted = false;  // false: no contact radius on the FE unloading curve (m = 1/2 kept)
  double rms = 0;                       // RMS(F_fit - F_FE)/F_max on the unloading samples
  int samples = 0;
};
// Needs a run with loading (ending at h_max) and at least two unloading samples.
// contact_radius_max_over_R: the law's a_L(h_max)/R at this run's h_max
// (fe_contact_radius_over_R of the fitted runs), the radius the DEM unloads
// from; m is fitted against it, not against the FE's last loading radius (a
// plateau of fem's staircase, below the contact edge).
UnloadingFit fit_unloading(const io::FeRun& run, double contact_radius_max_over_R);

// The law's bond at one FE run's h_max/R: effective strength over the FE's
// bonded area (F_b = sigma_eff pi a_FE(h_max)^2, a_FE = fe_bonded_radius_over_R)
// and work of separation per area pi a_L(h_max)^2 (calibrate/law/bond_fit.h).
struct BondAtRun {
  double h_max_over_R = 0, strength_Pa = 0, energy_J_per_m2 = 0;
};

struct LawFitOptions {
  double reference_stress_Pa = 0;  // force scale of the tables (the yield stress)
  double youngs_modulus_Pa = 0, poisson_ratio = 0.3;
  double radius_m = 0;             // granule radius of the FE runs
  double h_over_R_min = 1e-5;      // first table node at or below this
  double h_over_R_end = 0;         // last table node at or above this (>= the deepest run)
  int points_per_decade = 40;
  double bond_strength_Pa = 0, bond_energy_J_per_m2 = 0, tangential_bond_strength_Pa = 0;
  // When given (ordered by h_max): the pull-off and energy columns follow these
  // instead of bond_strength_Pa / bond_energy_J_per_m2, linear in ln h_max
  // between runs, held constant outside (as the unloading parameters).
  std::vector<BondAtRun> bond_at_runs;
};

// The tables from FE runs (ordered by h_max, all of radius options.radius_m)
// and their unloading fits. Throws io::InputError when the runs cannot make a
// valid table (non-increasing loading force, ...).
io::LawTables build_law_tables(const std::vector<io::FeRun>& runs, const std::vector<UnloadingFit>& fits,
                               const LawFitOptions& options);

// a_L/R on the FE virgin loading at h/R = x: interpolated as the tables are.
double fe_contact_radius_over_R(const std::vector<io::FeRun>& runs, double x);
// The FE's own contact radius a_FE/R at h/R = x on virgin loading, every
// sample kept (the radius the FE run to h_max = x bonds; at a run's h_max its
// last loading sample), from the shallowest run that reaches x.
double fe_bonded_radius_over_R(const std::vector<io::FeRun>& runs, double x);

// The rows of `run` on `phase` whose FE contact radius is the contact edge,
// the one selection a_L is fitted through (law_fit.cpp, contact_edge_samples): fem's
// radius moves one surface quadrature point at a time and sits still in
// between, lagging the continuum edge, so only the sample right after each
// step is the edge. Loading and reloading: the first sample of each step up
// (the leading corners a_L runs through); unloading: the same staircase read
// in increasing h (the radius is the outermost penetrating point, at or inside
// the edge both ways), i.e. the last sample before each step down. Tension:
// none (no compressive contact edge). In row order.
std::vector<std::size_t> fe_contact_edge_samples(const io::FeRun& run, io::FePhase phase);

}  // namespace greenbody::calibrate
