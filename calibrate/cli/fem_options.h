#pragma once
// Case-file plumbing shared by the calibrate subcommands: the [fem] table (which
// greenbody-fem, mesh, processes, run cache). Paths relative to the case:
// config::resolve_relative_to (common/case_file.h).
#include <filesystem>
#include <string>

#include "calibrate/fem_runner.h"
#include "common/case_file.h"

namespace greenbody::calibrate {

// Adds [fem]: executable, refinement, jobs, cache.
void add_fem_table(config::Schema& schema);
// The runner of [fem]; `default_cache` when fem.cache is empty; `self` is
// greenbody-calibrate, beside which greenbody-fem is looked for.
FemRunnerOptions fem_runner_options(const config::Case& c, const std::filesystem::path& default_cache,
                                    const std::string& self);
// "FILE: key 'dotted': message" (or "case (defaults and --set): ..."), for
// checks across keys that the schema cannot express.
std::string case_key_message(const config::Case& c, const std::string& dotted, const std::string& message);
// "%.17g": a real that reads back to the same double (fem --set values).
std::string format_real(double x);

}  // namespace greenbody::calibrate
