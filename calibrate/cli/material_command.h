#pragma once
// greenbody-calibrate material: granule plate tests in, material.toml out.
#include <string>

#include "common/atomic_file.h"
#include "common/case_file.h"

namespace greenbody::calibrate {

// Adds [tests] and [fit]; material_schema() is those and [fem].
void add_material_tables(config::Schema& schema);
config::Schema material_schema();
// `self` is the path of the running greenbody-calibrate, to find greenbody-fem beside it.
int run_material(const config::Case& c, const io::OutputDir& out, const std::string& command, const std::string& self);

}  // namespace greenbody::calibrate
