#pragma once
// The fem case file (DESIGN.md, "Case files"): its strict schema, the single
// source of defaults, validation and --print-defaults, and the Parameters it
// fills.
#include "common/case_file.h"
#include "fem/parameters.h"

namespace greenbody::fem {

config::Schema case_schema();
// Cross-key checks the schema cannot express are io::InputError naming the key.
Parameters parameters_from_case(const config::Case& c);

}  // namespace greenbody::fem
