#pragma once
// Pass-through tables: pipeline.toml carries the case of each sub-tool under a
// prefix ([dem.powder] is the [powder] table of the greenbody-dem case,
// [calibrate.fit] the [fit] table of the greenbody-calibrate case). Their keys
// are checked strictly together with the pipeline's own keys (unknown key,
// wrong type: file, line and key), against a schema read from the tool itself
// (`TOOL SUB --print-defaults`), so the pipeline never keeps a copy of another
// tool's schema. Ranges and choices are left to the tool, which checks the
// generated case again when it runs.
#include <string>
#include <string_view>
#include <vector>

#include "common/case_file.h"

namespace greenbody::pipeline {

// The tables and keys of a documented-defaults TOML (what --print-defaults
// prints), each key with the type and default it shows, added to `schema`
// under `prefix` ("dem" -> tables "dem.powder", ...). Throws io::InputError when
// the text does not parse (`origin` names where it came from).
void add_prefixed_tables(config::Schema& schema, std::string_view prefix, std::string_view documented_defaults,
                         std::string_view origin);

// The keys under `prefix` that were set in the pipeline case (file, --set or
// --quick), as a TOML document of the sub-tool's case with the prefix removed.
// Tables of the sub-tool appear in schema order, keys in table order.
std::string sub_case_toml(const config::Case& c, std::string_view prefix);

// A real as TOML text: shortest round trip, always with a '.' or an exponent.
std::string toml_real(double x);

// A value of `c` as TOML text (reals always with a '.' or exponent).
std::string toml_value(const config::Case& c, const std::string& dotted);

}  // namespace greenbody::pipeline
