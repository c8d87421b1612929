#pragma once
// The bond, in two steps (issue 5, deliverable 2 --pulloff):
//
//  1. identify_fe_bond: the FE cohesive bond (fem [bond]: strength sigma_b,
//     separation energy G_b) by inverse FE: Ceres least squares of bonded
//     granule_pair runs (pressed to each test's h_max at its own diameter,
//     unloaded, pulled to separation) against the measured pull-off forces.
//     sigma_b always; G_b only when the covariance says the tests resolve it.
//  2. fit_law_bond: the law's bond columns (pull-off F_b and work of separation
//     per bonded area, dem/law/contact.h BondEnvelope) per bonded FE grid run,
//     by driving the DEM's own law (LawTester, calibrate/law_check.h) through
//     the run's history. The law's F_b = sigma_eff pi a_FE(h_max)^2 carries an
//     effective strength per h_max over the FE's bonded area: the FE pull-off
//     is not sigma_b pi a_max^2 (the cohesive zone fails from its edge inwards,
//     and the energy limits it once G_b ~ sigma_b^2 a / E*), so sigma_eff <
//     sigma_b and falls with h_max. sigma_eff makes the law's pull-off the
//     FE's; G_eff is fitted to the tension branch.
#include <functional>
#include <string>
#include <vector>

#include "calibrate/law/granule_strength.h"
#include "calibrate/law/law_fit.h"
#include "common/law_file.h"

namespace greenbody::calibrate {

class FemRunner;

// The largest tension of an FE run (max -F_N on its tension samples) [N]; 0 without.
double fe_pull_off_force(const io::FeRun& run);
// The work of separation of an FE run: the area under its tension branch [J].
double fe_work_of_separation(const io::FeRun& run);

// ------------------------------------------------------------------ 1. inverse FE
struct BondParameters {
  double strength_Pa = 0, energy_J_per_m2 = 0;
};
// Pull-off force of every test for each parameter point (one batch: the FE
// runs of a Jacobian go out together); result[p][t].
using PullOffModel =
    std::function<std::vector<std::vector<double>>(const std::vector<BondParameters>& points)>;

struct FeBondFitOptions {
  BondParameters start;          // energy_J_per_m2 is also the value kept when G_b is not resolved
  double relative_step = 0.03;   // forward difference in ln(parameter)
  double resolve_energy_below = 0.25;  // G_b is fitted when its relative SE (sigma_b fitted with it) is below this
  int max_iterations = 12;
  // Converged when the Gauss-Newton step still to go from an accepted point is
  // below this many standard errors of the free parameters (0: Ceres' own
  // tolerances only).
  double step_tolerance = 0.1;
  bool verbose = true;           // a line per iteration
};

struct FeBondFit {
  double strength_Pa = 0, strength_se = 0;  // sigma_b and its SE (conditional on G_b when G_b is kept)
  double energy_J_per_m2 = 0, energy_se = 0;  // +inf when not identifiable
  bool energy_fitted = false;
  double energy_relative_se_joint = 0;      // SE(G_b)/G_b of the joint (sigma_b, G_b) covariance, +inf: rank deficient
  double correlation = 0;                   // of (ln sigma_b, ln G_b) in the joint covariance
  std::string energy_note;                  // why G_b was fitted or kept
  double rms_relative = 0;                  // RMS(F_FE/F_test - 1)
  std::vector<double> predicted;            // F_FE per test at the solution [N]
  int iterations = 0;
  std::string termination;
};

// The start of identify_fe_bond in closed form: the strength-controlled bond
// F_b = sigma_b pi a_max^2 (fit_bond_strength, Olsson & Larsson 2015 sec. 4)
// with a_max the FE virgin-loading contact radius of `loading` (one pair run
// at least as deep as the deepest test, its bond irrelevant before the unload)
// at each test's h_max/R, scaled to the test's diameter (self-similar loading).
// The FE pull-off falls below sigma_b pi a_max^2 (the cohesive zone fails from
// its edge inwards), so this start lies below the inverse-FE sigma_b.
BondStrengthFit closed_form_bond_start(const std::vector<PullOffTest>& tests, const io::FeRun& loading);

// Throws io::InputError when a test has no pull-off force > 0.
FeBondFit identify_fe_bond(const std::vector<PullOffTest>& tests, const PullOffModel& model,
                           const FeBondFitOptions& options);

// The bonded granule_pair runs through greenbody-fem: `base` (material and
// load-step overrides) plus the pair at the test's diameter and h_max.
PullOffModel fem_pull_off_model(FemRunner& runner, const std::vector<PullOffTest>& tests,
                                const std::vector<std::string>& base, int tension_steps);
// fem --set overrides of a bond (empty for strength 0).
std::vector<std::string> fem_bond_overrides(const BondParameters& bond, int tension_steps);

// ------------------------------------------------------------------ 2. the law's bond
struct LawBondFit {
  double h_max_over_R = 0;
  double fe_pull_off_N = 0, law_pull_off_N = 0;
  double fe_work_J = 0, law_work_J = 0;
  BondAtRun bond;                 // sigma_eff, G_eff at this run's table node
  double tension_rms = 0;         // RMS(T_law - T_FE)/F_b,FE on the run's tension samples
};
// For every run with tension samples: sigma_eff = F_b,FE/(pi a_FE(h_max)^2)
// (the law's pull-off is the FE's), G_eff by Ceres through the DEM law on the
// tension branch. Runs without tension are skipped. `options` as for
// build_law_tables.
std::vector<LawBondFit> fit_law_bond(const std::vector<io::FeRun>& runs, const std::vector<UnloadingFit>& fits,
                                     const LawFitOptions& options);

}  // namespace greenbody::calibrate
