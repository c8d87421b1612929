#pragma once
// `greenbody-calibrate check`: re-evaluate the law stored in a contact_law.h5
// against the FE curves stored beside it, branch by branch. This is what CI
// runs on a regenerated law: a law that drifted from its FE runs fails.
#include <map>
#include <string>
#include <vector>

#include "common/law_file.h"

namespace greenbody::calibrate {

// Branch names of the residual table, in FePhase order (the first rows of
// check_branch_table()).
const std::vector<std::string>& law_branches();

// Beside the force branches, a run that unloaded to zero force is checked on
// its residual approach, |h_r,law - h_r,FE| / h_max.
inline constexpr const char* residual_approach_branch = "residual_approach";

// A run with tension samples (a bonded FE run) is checked on its pull-off
// force too, |F_b,law - F_b,FE| / F_b,FE.
inline constexpr const char* pull_off_branch = "pull_off";

// The law's tangential stiffness k_t = 8 G* a (Mindlin) against 8 G* a_FE on
// the FE's compressive samples where the FE radius is the contact edge
// (fe_contact_edge_samples, calibrate/law/law_fit.h: not the plateau samples
// of fem's stepwise radius), RMS(k_t,law - k_t,FE)/max k_t,FE (= the contact
// radius's relative RMS).
inline constexpr const char* tangential_stiffness_branch = "tangential_stiffness";

// Every branch `check` can check, with a tolerance of its own: law_branches(),
// then residual_approach_branch, pull_off_branch, tangential_stiffness_branch.
// The one list of them: names, built-in limits and the schema's [tolerance]
// keys (law_command.cpp) all come from it, so a new branch has them all.
struct CheckBranch {
  std::string name;
  double builtin_tolerance;  // see builtin_tolerance()
  std::string residual;      // what its residual measures (the [tolerance] key's doc)
};
const std::vector<CheckBranch>& check_branch_table();
const std::vector<std::string>& check_branches();  // the table's names

// The limit `check` applies to a branch unless --tolerance overrides it:
// issue 5's (load 0.02, unload 0.03, residual_approach 0.03 of h_max,
// pull_off 0.05) and `law`'s own for reload 0.03, tension 0.05,
// tangential_stiffness 0.10. The file's /fit/tolerance applies only where it
// is tighter: a file cannot loosen the check of itself. std::logic_error for
// a name that is not in check_branches().
double builtin_tolerance(const std::string& branch);

struct BranchResidual {
  std::string run, branch;
  bool held_out = false;  // the run's role: not used in the fit (io::fe_run_held_out)
  int samples = 0;
  int candidates = 0;    // tangential_stiffness: the compressive samples it chose `samples` from (0: not a choice)
  double rms = 0;        // RMS(F_law - F_FE) / max |F_FE| of the run (residual_approach: |dh_r|/h_max,
                         // pull_off: relative)
  double tolerance = 0;
  bool passed() const { return samples == 0 || rms <= tolerance; }
};

// The limit a branch was checked at and where it came from.
struct BranchLimit {
  std::string branch;
  double tolerance = 0;
  std::string source;  // "--tolerance", "built-in", "file (tighter than built-in X)",
                       // "built-in (file asks X, not used)"
};

struct CheckReport {
  std::vector<BranchResidual> rows;
  std::vector<BranchLimit> limits;  // one per check branch, in check_branches() order
  bool passed() const;
  // The largest residual on `branch` over the fit (or held-out) runs; -1: no row.
  double worst(const std::string& branch, bool held_out) const;
  // The limit of each branch and its source, then one line per run and
  // branch, the fitted runs first, then the held-out ones, then the worst
  // residual per branch of each, for the terminal.
  std::string table() const;
};

// Tolerance per check branch (names of check_branches()); a branch not given
// takes builtin_tolerance(), or the file's /fit/tolerance where tighter.
using ToleranceOverrides = std::map<std::string, double>;

// Drives the tabulated law of `law` through every /fe_runs/<name> approach
// history (equal pair of the run's radius, no shear) and compares the normal
// force per phase, on fitted and held-out runs alike, with the same
// tolerances. Throws io::InputError for an override of an unknown branch.
CheckReport check_law(const io::LawFile& law, const ToleranceOverrides& tolerance = {});
// "BRANCH=X" of `check --tolerance` into `tolerance`; io::InputError for an
// unknown branch or a value that is not a number > 0.
void parse_tolerance(const std::string& branch_is_value, ToleranceOverrides& tolerance);
std::string format_tolerance(double x);  // "%.3g"

// The law's normal force at every sample of `run` (the history check_law drives).
std::vector<double> law_forces(const io::LawFile& law, const io::FeRun& run);
std::vector<double> law_forces(const io::LawTables& tables, const io::FeRun& run);

// The law's pull-off force and work of separation for the run's h_max: the
// DEM law pressed to h_max and pulled to the run's last approach in fine steps
// (the FE samples are too coarse to catch the law's peak).
struct LawBondResponse {
  double pull_off_N = 0, work_J = 0;
};
LawBondResponse law_bond_response(const io::LawTables& tables, const io::FeRun& run);

}  // namespace greenbody::calibrate
