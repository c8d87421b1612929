#include "dem/cli/commands.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>

#include "common/cli.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/json.h"
#include "common/law_file.h"
#include "dem/law/law_case.h"
#include "dem/law/law_tester.h"
#include "dem/law/sampling.h"

namespace greenbody::dem {

using config::Range;

config::Schema law_test_schema() {
  config::Schema s("greenbody-dem law-test");
  add_law_schema(s);
  add_pair_schema(s);
  // The default program shows every branch of the elastic-plastic preset:
  // virgin loading, partial unloading into (damaging) tension and reloading,
  // deeper loading, unloading into bonded tension until the bond breaks,
  // elastic recompression of the broken contact, then shear forth and back at
  // constant approach until it slides (Coulomb cap), and separation.
  s.table("program", "The prescribed history: piecewise linear through the waypoints")
      .real_list("h_over_R", {0, 0.1, 0.07, 0.2, 0.14, 0.19, 0.19, 0.19, 0.14}, "",
                 "approach h at the waypoints, in units of pair.radius_m")
      .real_list("tangential_over_R", {0, 0, 0, 0, 0, 0, 0.02, -0.01, -0.01}, "",
                 "tangential displacement u_t at the waypoints, in units of pair.radius_m (same count as h_over_R)")
      .integer("steps_per_segment", 400, "law evaluations per segment", Range::at_least(1))
      .real("step_time_s", 1e-6, "s", "duration of one step (sets the rates the damping sees)", Range::above(0));
  return s;
}

namespace {
std::string law_test_columns_doc() {
  return "h_m approach; u_t_m tangential displacement; F_N_N normal force (> 0 compressive); F_T_N tangential "
         "force on granule 1 along u_t; a_m contact radius; branch loading|unloading|tension|separated; "
         "bond none|intact|broken";
}
}  // namespace

int run_law_test(const config::Case& c, const io::OutputDir& out, const std::string& command) {
  const ContactLaw law = make_contact_law(c);
  const ContactPair pair = make_contact_pair(c);
  const double R = granule_radius(c);
  LoadProgram program;
  for (const double x : c.real_list("program.h_over_R")) program.approach.push_back(x * R);
  for (const double x : c.real_list("program.tangential_over_R")) program.tangential_displacement.push_back(x * R);
  if (program.approach.size() < 2 || program.approach.size() != program.tangential_displacement.size())
    throw case_error(c, "program.tangential_over_R",
                     "needs as many waypoints as 'program.h_over_R' (" + std::to_string(program.approach.size()) +
                         "), and at least 2");
  program.steps_per_segment = static_cast<int>(c.integer("program.steps_per_segment"));
  program.step_time = c.real("program.step_time_s");

  const auto t0 = std::chrono::steady_clock::now();
  const auto records = run_law_test(law, pair, program);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  out.write_effective_case(c, command);
  io::CsvWriter csv(out.path_of("law_test.csv"), {"step", "time_s", "h_m", "u_t_m", "F_N_N", "F_T_N", "a_m",
                                                  "branch", "h_max_m", "h_r_m", "bond", "tangential_cap_N"});
  csv.comment("greenbody-dem law-test, law.family = " + law.family() + "; " + law_test_columns_doc());
  double F_max = 0, pull_off = 0;
  int breaks = 0, first_break = -1;
  const auto z = [](double x) { return x == 0 ? 0.0 : x; };  // -0 (e.g. no tangential force, negated) as 0
  for (const auto& r : records) {
    csv.row({r.step, z(r.time), z(r.approach), z(r.tangential_displacement), z(r.response.normal_force),
             z(r.response.tangential_force.x()), z(r.response.contact_radius), branch_name(r.response.branch),
             z(r.h_max), z(r.residual_approach), bond_name(r.bond), z(r.response.tangential_cap)});
    F_max = std::max(F_max, r.response.normal_force);
    pull_off = std::max(pull_off, -r.response.normal_force);
    if (r.response.bond_broke && breaks++ == 0) first_break = r.step;
  }
  csv.commit();

  io::JsonObject summary;
  summary.add("tool", cli::version_string("greenbody-dem law-test"))
      .add("law_family", law.family())
      .add("steps", static_cast<long>(records.size()) - 1)
      .add("h_max_m", records.back().h_max)
      .add("F_max_N", F_max)
      .add("pull_off_force_N", pull_off)
      .add("residual_approach_m", records.back().residual_approach)
      .add("work_done_J", work_done(records))
      .add("bond_breaks", breaks)
      .add("first_break_step", first_break)
      .add("case_sha256", c.sha256())
      .add("wall_time_s", seconds);
  out.write("summary.json", summary.str());
  std::printf("law-test %s: %zu steps, F_max = %.6g N, pull-off = %.6g N, work done %.6g J, bond breaks %d -> %s\n",
              law.family().c_str(), records.size() - 1, F_max, pull_off, work_done(records), breaks,
              out.path_of("law_test.csv").c_str());
  return 0;
}

config::Schema law_table_schema() {
  config::Schema s("greenbody-dem law-table");
  add_law_schema(s);
  add_pair_schema(s);
  const TableGrid grid;
  s.table("table", "The grid of h/R (= h_max/R) the law is sampled on; pair.radius_m is the reference radius")
      .real("h_over_R_min", grid.h_over_R_min, "", "smallest h/R of the grid", Range::above(0))
      .real("h_over_R_max", grid.h_over_R_max, "", "largest h/R of the grid", Range::above(0))
      .integer("points_per_decade", grid.points_per_decade, "grid density (log-uniform)", Range::between(4, 100000));
  return s;
}

int run_law_table(const config::Case& c, const io::OutputDir& out, const std::string& command) {
  if (c.string("law.family") == "tabulated")
    throw case_error(c, "law.family",
                     "law-table samples an analytic preset; choose \"hertz_mindlin\" or \"elastic_plastic_adhesive\"");
  const ContactLaw law = make_contact_law(c);
  TableGrid grid;
  grid.h_over_R_min = c.real("table.h_over_R_min");
  grid.h_over_R_max = c.real("table.h_over_R_max");
  grid.points_per_decade = static_cast<int>(c.integer("table.points_per_decade"));
  if (!(grid.h_over_R_max > grid.h_over_R_min))
    throw case_error(c, "table.h_over_R_max", "must exceed 'table.h_over_R_min'");

  io::LawFile file;
  file.law_family = "tabulated";
  file.tables = sample_tables(law, granule_radius(c), natural_reference_stress(law), grid);
  file.provenance.tool_version = cli::version_string("greenbody-dem law-table");
  file.provenance.created_utc = io::utc_timestamp();
  file.provenance.case_sha256 = c.sha256();
  file.provenance.command = command;
  // The preset's parameters, exact (no fit: standard errors 0).
  const auto add = [&](const char* name, const char* unit, double value) {
    file.parameters.names.push_back(name);
    file.parameters.units.push_back(unit);
    file.parameters.values.push_back(value);
    file.parameters.standard_errors.push_back(0.0);
  };
  add("youngs_modulus_Pa", "Pa", c.real("law.youngs_modulus_Pa"));
  add("poisson_ratio", "", c.real("law.poisson_ratio"));
  if (law.family() == "elastic_plastic_adhesive") {
    const std::pair<const char*, const char*> keys[] = {
        {"yield_stress_Pa", "Pa"},  {"hardness_factor", ""},       {"plastic_radius_factor", ""},
        {"bond_strength_Pa", "Pa"}, {"bond_energy_J_per_m2", "J/m^2"}, {"tangential_bond_strength_Pa", "Pa"}};
    for (const auto& [key, unit] : keys) add(key, unit, c.real(std::string("law.") + key));
  }
  const std::size_t n = file.parameters.values.size();
  file.parameters.covariance.assign(n * n, 0.0);

  out.write_effective_case(c, command);
  io::write_law_file(out.path_of("contact_law.h5"), file);
  std::printf("law-table: %s sampled on %zu nodes (h/R %.3g .. %.3g) -> %s\n", law.family().c_str(),
              file.tables.h_over_R.size(), grid.h_over_R_min, grid.h_over_R_max,
              out.path_of("contact_law.h5").c_str());
  return 0;
}

}  // namespace greenbody::dem
