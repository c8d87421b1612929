#include "calibrate/cli/fem_options.h"

#include <cstdio>

namespace greenbody::calibrate {

void add_fem_table(config::Schema& s) {
  s.table("fem", "The FE runs (greenbody-fem processes, cached by a hash of their inputs)")
      .string("executable", "", "greenbody-fem to run; empty: the one beside greenbody-calibrate")
      .string("refinement", "coarse", "mesh refinement level of the FE runs (a geometry.refinement of fem)")
      .integer("jobs", 2, "FE runs at a time (processes)", config::Range::between(1, 256))
      .string("cache", "", "folder of the FE runs, reused across calibrations; empty: OUT/fe_runs");
}

FemRunnerOptions fem_runner_options(const config::Case& c, const std::filesystem::path& default_cache,
                                    const std::string& self) {
  FemRunnerOptions o;
  o.executable = c.string("fem.executable").empty() ? std::filesystem::path(self).parent_path() / "greenbody-fem"
                                                    : config::resolve_relative_to(c.source(), c.string("fem.executable"));
  o.cache = c.string("fem.cache").empty() ? default_cache : config::resolve_relative_to(c.source(), c.string("fem.cache"));
  o.jobs = static_cast<int>(c.integer("fem.jobs"));
  o.base_overrides = {"geometry.refinement=" + c.string("fem.refinement")};
  return o;
}

std::string case_key_message(const config::Case& c, const std::string& dotted, const std::string& message) {
  return (c.source().empty() ? std::string("case (defaults and --set)") : c.source().string()) + ": key '" + dotted +
         "': " + message;
}

std::string format_real(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

}  // namespace greenbody::calibrate
