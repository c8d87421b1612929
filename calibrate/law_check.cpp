#include "calibrate/law_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include "calibrate/law/bond_fit.h"
#include "calibrate/law/law_fit.h"
#include "common/errors.h"
#include "dem/law/contact_law.h"
#include "dem/law/law_tester.h"

namespace greenbody::calibrate {

const std::vector<CheckBranch>& check_branch_table() {
  // Issue 5, "Done when": load < 2 % of the force range, unloading < 3 %,
  // residual approach < 3 % of h_max, pull-off < 5 %; reload, tension and the
  // tangential stiffness keep the limits `law` has always written (the last
  // one: the coarse mesh's contact radius moves node by node, 0.033 R).
  static const std::vector<CheckBranch> table = {
      {"load", 0.02, "RMS(F_law - F_FE)/F_max on loading"},
      {"unload", 0.03, "RMS(F_law - F_FE)/F_max on unloading"},
      {"reload", 0.03, "RMS(F_law - F_FE)/F_max on reloading"},
      {"tension", 0.05, "RMS(F_law - F_FE)/F_max in tension"},
      {residual_approach_branch, 0.03, "|h_r,law - h_r,FE| / h_max"},
      {pull_off_branch, 0.05, "|F_b,law - F_b,FE| / F_b,FE per bonded FE run"},
      {tangential_stiffness_branch, 0.10,
       "RMS(k_t,law - 8 G* a_FE) / max(8 G* a_FE) on the compressive FE samples (Mindlin k_t = 8 G* a: the law's "
       "contact radius against the FE's, which moves node by node: coarse mesh 0.033 R)"}};
  return table;
}

const std::vector<std::string>& law_branches() {
  // The first rows of the table, one per FePhase.
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (int phase = 0; phase <= static_cast<int>(io::FePhase::tension); ++phase)
      n.push_back(check_branch_table()[phase].name);
    return n;
  }();
  return names;
}

const std::vector<std::string>& check_branches() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& b : check_branch_table()) n.push_back(b.name);
    return n;
  }();
  return names;
}

double builtin_tolerance(const std::string& branch) {
  for (const auto& b : check_branch_table())
    if (b.name == branch) return b.builtin_tolerance;
  throw std::logic_error("builtin_tolerance: no built-in limit for branch '" + branch + "'");
}

namespace {
std::string format_residual(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", x);
  return b;
}

std::string branch_list() {
  std::string s;
  for (const auto& b : check_branches()) s += (s.empty() ? "" : ", ") + b;
  return s;
}

// The FE run is a granule pair flattened against its symmetry plane: an equal
// pair of the run's radius, driven through the run's approach history. Masses
// do not matter without damping.
std::vector<dem::LawTestRecord> drive(const dem::ContactLaw& law, const io::FeRun& run) {
  const dem::ContactPair pair = dem::ContactPair::particles(run.radius_m, run.radius_m, 1.0, 1.0, 0.0);
  dem::LoadProgram program;
  program.approach = run.h_m;
  program.tangential_displacement.assign(run.h_m.size(), 0.0);
  program.steps_per_segment = 1;
  return dem::run_law_test(law, pair, program);
}

}  // namespace

LawBondResponse law_bond_response(const io::LawTables& tables, const io::FeRun& run) {
  const dem::ContactLaw law(dem::TabulatedNormal(tables), dem::DampingParameters{1.0});
  const dem::ContactPair pair = dem::ContactPair::particles(run.radius_m, run.radius_m, 1.0, 1.0, 0.0);
  // Waypoints: h_max, the FE's last sample before tension (about h_r), its
  // peak tension and its end: 5000 steps from h_r to the FE peak put the
  // sampled law peak within ~1e-4 F_b of the law's own (its peak opening is of
  // the FE's order).
  double h_max = 0;
  std::size_t first = run.h_m.size(), peak = 0;
  for (std::size_t i = 0; i < run.h_m.size(); ++i) {
    h_max = std::max(h_max, run.h_m[i]);
    if (run.phase[i] == static_cast<int>(io::FePhase::tension)) {
      if (first == run.h_m.size()) first = i;
      if (-run.F_N[i] > -run.F_N[peak] || run.phase[peak] != run.phase[i]) peak = i;
    }
  }
  dem::LoadProgram program;
  program.approach = {0.0, h_max};
  if (first < run.h_m.size()) program.approach.insert(program.approach.end(), {run.h_m[first - 1], run.h_m[peak]});
  program.approach.push_back(std::min(run.h_m.back(), h_max));
  program.tangential_displacement.assign(program.approach.size(), 0.0);
  program.steps_per_segment = 5000;
  LawBondResponse b;
  const auto records = dem::run_law_test(law, pair, program);
  for (std::size_t i = 1; i < records.size(); ++i) {
    const double T0 = -records[i - 1].response.normal_force, T1 = -records[i].response.normal_force;
    b.pull_off_N = std::max(b.pull_off_N, T1);
    if (T0 > 0 || T1 > 0)  // work of separation: tension over the opening (h falls)
      b.work_J += 0.5 * (std::max(T0, 0.0) + std::max(T1, 0.0)) * (records[i - 1].approach - records[i].approach);
  }
  return b;
}

bool CheckReport::passed() const {
  return std::all_of(rows.begin(), rows.end(), [](const BranchResidual& r) { return r.passed(); });
}

double CheckReport::worst(const std::string& branch, bool held_out) const {
  double w = -1;
  for (const auto& r : rows)
    if (r.branch == branch && r.held_out == held_out && r.samples > 0) w = std::max(w, r.rms);
  return w;
}

std::string CheckReport::table() const {
  std::string out;
  char line[200];
  if (!limits.empty()) out += "limits per branch:\n";
  for (const auto& l : limits) {
    std::snprintf(line, sizeof line, "  %-25s %9.3e   %s\n", l.branch.c_str(), l.tolerance, l.source.c_str());
    out += line;
  }
  for (const bool held_out : {false, true}) {
    const bool any = std::any_of(rows.begin(), rows.end(), [&](const BranchResidual& r) { return r.held_out == held_out; });
    if (!any) continue;
    out += held_out ? "held-out FE runs (not used in the fit):\n" : "fitted FE runs:\n";
    out += "run                          branch                samples   rms/F_max   tolerance   result\n";
    for (const auto& r : rows) {
      if (r.held_out != held_out) continue;
      const std::string samples = std::to_string(r.samples) + (r.candidates > 0 ? "/" + std::to_string(r.candidates) : "");
      std::snprintf(line, sizeof line, "%-28s %-20s %7s   %9.3e   %9.3e   %s\n", r.run.c_str(), r.branch.c_str(),
                    samples.c_str(), r.rms, r.tolerance, r.samples == 0 ? "-" : (r.passed() ? "ok" : "FAIL"));
      out += line;
    }
  }
  out += "worst residual per branch   fitted       held-out\n";  // (rms column above)
  for (const auto& b : check_branches()) {
    const double f = worst(b, false), h = worst(b, true);
    if (f < 0 && h < 0) continue;
    const auto cell = [](double x) { return x < 0 ? std::string("-") : format_residual(x); };
    std::snprintf(line, sizeof line, "  %-25s %-12s %s\n", b.c_str(), cell(f).c_str(), cell(h).c_str());
    out += line;
  }
  return out;
}

CheckReport check_law(const io::LawFile& file, const ToleranceOverrides& override_tolerance) {
  if (file.fe_runs.empty())
    throw io::InputError("contact_law.h5 has no /fe_runs: there is nothing to check the law against (a file made by "
                         "`greenbody-dem law-table` holds only a sampled preset; `greenbody-calibrate law` stores "
                         "the FE curves it fitted)");
  const auto& all = check_branches();
  for (const auto& [branch, value] : override_tolerance)
    if (std::find(all.begin(), all.end(), branch) == all.end())
      throw io::InputError("unknown tolerance branch '" + branch + "': the branches are " + branch_list());
  // The override, else the built-in limit, or the file's /fit/tolerance where
  // it is tighter: the file's own numbers never loosen its check (a doctored
  // file with /fit/tolerance = 10 would pass anything), and a branch missing
  // from /fit/tolerance is checked at the built-in limit, not skipped.
  CheckReport report;
  const auto tolerance_of = [&](const std::string& branch) {
    BranchLimit l{branch, builtin_tolerance(branch), "built-in"};
    const auto it = std::find(file.fit.branches.begin(), file.fit.branches.end(), branch);
    const double asked = it != file.fit.branches.end() && static_cast<std::size_t>(it - file.fit.branches.begin()) <
                                                               file.fit.tolerance.size()
                             ? file.fit.tolerance[it - file.fit.branches.begin()]
                             : NAN;
    if (const auto o = override_tolerance.find(branch); o != override_tolerance.end())
      l = {branch, o->second, "--tolerance"};
    else if (asked < l.tolerance)
      l = {branch, asked, "file /fit/tolerance (tighter than the built-in " + format_tolerance(l.tolerance) + ")"};
    else if (asked > l.tolerance)
      l.source = "built-in (file asks " + format_tolerance(asked) + ", checked at " + format_tolerance(l.tolerance) +
                 ": a file cannot loosen its own check; use --tolerance)";
    report.limits.push_back(l);
    return l.tolerance;
  };
  const auto& names = law_branches();
  std::vector<double> tolerance;
  for (const auto& b : names) tolerance.push_back(tolerance_of(b));
  const dem::ContactLaw law(dem::TabulatedNormal(file.tables), dem::DampingParameters{1.0});
  const double hr_tolerance = tolerance_of(residual_approach_branch);
  const double pull_off_tolerance = tolerance_of(pull_off_branch);
  const double kt_tolerance = tolerance_of(tangential_stiffness_branch);

  for (const auto& [name, run] : file.fe_runs) {
    const auto records = drive(law, run);
    double F_max = 0;
    for (const double F : run.F_N) F_max = std::max(F_max, std::abs(F));
    std::vector<double> sum(names.size(), 0.0);
    std::vector<int> count(names.size(), 0);
    for (std::size_t i = 0; i < run.h_m.size(); ++i) {
      const int b = run.phase[i];
      const double d = records[i].response.normal_force - run.F_N[i];
      sum[b] += d * d;
      ++count[b];
    }
    for (std::size_t b = 0; b < names.size(); ++b) {
      BranchResidual r;
      r.run = name;
      r.held_out = run.held_out();
      r.branch = names[b];
      r.samples = count[b];
      r.rms = count[b] > 0 && F_max > 0 ? std::sqrt(sum[b] / count[b]) / F_max : 0.0;
      r.tolerance = tolerance[b];
      report.rows.push_back(r);
    }
    // Tangential stiffness: the DEM's Mindlin k_t = 8 G* a (contact_law.h),
    // G* from the tables' E and nu (the fitted material), against 8 G* a_FE.
    // G* cancels: this is the law's contact radius against the FE's; the
    // Mindlin form itself the normal-only FE pair cannot test
    // (calibrate/README.md). Only where the FE radius is the contact edge:
    // fem's radius moves one surface quadrature point at a time and sits
    // still in between (coarse mesh: steps of 0.04-0.065 R), so its plateau
    // samples lag the continuum edge by up to a step, and with a_max only 1-3
    // steps they alone gave an RMS of ~ step/sqrt(3) of a_max (0.10-0.14 at
    // the shallowest runs) that says nothing about the law. The samples are
    // the ones a_L is fitted through (fe_contact_edge_samples, law_fit.h: the
    // first sample of each step on loading, the last on unloading);
    // `samples` prints used/compressive.
    double a_max = 0, sum_a = 0;
    int n_a = 0, compressive = 0;
    for (std::size_t i = 0; i < run.h_m.size(); ++i) {
      a_max = std::max(a_max, run.a_m[i]);
      compressive += run.phase[i] != static_cast<int>(io::FePhase::tension) && run.F_N[i] > 0;
    }
    std::vector<std::size_t> edge;
    for (const auto phase : {io::FePhase::load, io::FePhase::unload, io::FePhase::reload})
      for (const std::size_t i : fe_contact_edge_samples(run, phase)) edge.push_back(i);
    for (const std::size_t i : edge) {
      if (!(run.F_N[i] > 0) || !(a_max > 0)) continue;  // compressive samples only
      const double d = records[i].response.contact_radius - run.a_m[i];
      sum_a += d * d;
      ++n_a;
    }
    if (n_a > 0) {
      BranchResidual r;
      r.run = name;
      r.held_out = run.held_out();
      r.branch = tangential_stiffness_branch;
      r.samples = n_a;
      r.candidates = compressive;
      r.rms = std::sqrt(sum_a / n_a) / a_max;
      r.tolerance = kt_tolerance;
      report.rows.push_back(r);
    }
    // Residual approach: where the FE unloading reached zero force (fem stops
    // there, within 1e-4 h_max), or, in a bonded run, where it crosses zero
    // into tension (linear between the samples either side).
    std::size_t last = run.h_m.size() - 1;
    while (last > 0 && run.phase[last] == static_cast<int>(io::FePhase::tension)) --last;
    const bool into_tension = last + 1 < run.h_m.size();
    double h_r_FE = NAN;
    if (run.phase[last] == static_cast<int>(io::FePhase::unload)) {
      if (run.F_N[last] <= 1e-3 * F_max) h_r_FE = run.h_m[last];
      else if (into_tension && run.F_N[last + 1] < 0)
        h_r_FE = run.h_m[last] + (run.h_m[last + 1] - run.h_m[last]) * run.F_N[last] / (run.F_N[last] - run.F_N[last + 1]);
    }
    if (!std::isnan(h_r_FE)) {
      double h_max = 0;
      for (std::size_t i = 0; i < run.h_m.size(); ++i) h_max = std::max(h_max, run.h_m[i]);
      BranchResidual r;
      r.run = name;
      r.held_out = run.held_out();
      r.branch = residual_approach_branch;
      r.samples = 1;
      r.rms = h_max > 0 ? std::abs(records[last].residual_approach - h_r_FE) / h_max : 0.0;
      r.tolerance = hr_tolerance;
      report.rows.push_back(r);
    }
    // Pull-off: the law's peak tension for this h_max against the FE's.
    if (const double T_FE = fe_pull_off_force(run); T_FE > 0) {
      BranchResidual r;
      r.run = name;
      r.held_out = run.held_out();
      r.branch = pull_off_branch;
      r.samples = 1;
      r.rms = std::abs(law_bond_response(file.tables, run).pull_off_N - T_FE) / T_FE;
      r.tolerance = pull_off_tolerance;
      report.rows.push_back(r);
    }
  }
  return report;
}

void parse_tolerance(const std::string& text, ToleranceOverrides& tolerance) {
  const auto eq = text.find('=');
  const std::string branch = text.substr(0, eq);
  const auto& all = check_branches();
  if (eq == std::string::npos || std::find(all.begin(), all.end(), branch) == all.end())
    throw io::InputError("--tolerance " + text + ": expected BRANCH=X with BRANCH one of " + branch_list());
  const std::string value = text.substr(eq + 1);
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !(x > 0) || !std::isfinite(x))
    throw io::InputError("--tolerance " + text + ": '" + value + "' is not a number > 0");
  tolerance[branch] = x;
}

std::string format_tolerance(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

std::vector<double> law_forces(const io::LawFile& file, const io::FeRun& run) { return law_forces(file.tables, run); }

std::vector<double> law_forces(const io::LawTables& tables, const io::FeRun& run) {
  const dem::ContactLaw law(dem::TabulatedNormal(tables), dem::DampingParameters{1.0});
  std::vector<double> F;
  for (const auto& r : drive(law, run)) F.push_back(r.response.normal_force);
  return F;
}

}  // namespace greenbody::calibrate
