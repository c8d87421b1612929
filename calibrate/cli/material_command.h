#pragma once
// greenbody-calibrate material: granule plate tests in, material.toml out (with
// --fractures also the Weibull fracture threshold: fracture.toml).
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/case_file.h"

namespace greenbody::calibrate {

// Adds [tests] and [fit]; material_schema() is those, [inputs] fractures,
// [fracture] (calibrate/fracture_fit.h) and [fem].
void add_material_tables(config::Schema& schema);
config::Schema material_schema();

// A value of the case as TOML text (fem --set overrides, input stamps).
std::string toml_value(const config::Case& c, const config::KeySpec& k, const std::string& dotted);
// The [material] keys given in a material.toml (loaded with the fem case
// schema), as fem --set overrides: what every FE run at the identified material
// gets, in `material` (fracture runs) and `law` alike, so their cache keys agree.
std::vector<std::string> material_overrides(const config::Case& material_toml);
// `self` is the path of the running greenbody-calibrate, to find greenbody-fem beside it.
int run_material(const config::Case& c, const io::OutputDir& out, const std::string& command, const std::string& self);

}  // namespace greenbody::calibrate
