#pragma once
// greenbody-calibrate law: material.toml in, contact_law.h5 out (FE pair runs,
// tables, bond strength from pull-off tests, Weibull fracture threshold).
// greenbody-calibrate all: material, then law, resumable.
#include <string>

#include "common/atomic_file.h"
#include "common/case_file.h"

namespace greenbody::calibrate {

// Adds [inputs], [pair], [runs], [tables], [bond], [fracture], [tolerance].
void add_law_tables(config::Schema& schema);
config::Schema law_schema();  // those and [fem]
config::Schema all_schema();  // material's [tests] and [fit], the law's tables, [fem]

// `self`: the running greenbody-calibrate (greenbody-fem is looked for beside it).
// Returns 0, or 1 when the law misses an FE run by more than a tolerance (the
// file is written all the same, with its residual table).
int run_law(const config::Case& c, const io::OutputDir& out, const std::string& command, const std::string& self);
int run_all(const config::Case& c, const io::OutputDir& out, const std::string& command, const std::string& self);

}  // namespace greenbody::calibrate
