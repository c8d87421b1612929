#pragma once
// The [law] and [pair] tables of a case file, shared by every dem subcommand
// (law-test, law-table and, later, the DEM run), and what they build.
#include <filesystem>

#include "common/case_file.h"
#include "common/errors.h"
#include "dem/law/contact_law.h"

namespace greenbody::dem {

// Adds [law]: the family and the parameters of the analytic presets.
void add_law_schema(config::Schema& schema);
// Adds [pair]: the two bodies of one contact (a granule and a granule or a wall).
void add_pair_schema(config::Schema& schema);

// Builds the law of [law]. A tabulated law reads law.file (relative paths are
// taken from the case file's folder). Keys that do not apply to the chosen
// family are an error, so a user never believes a value was used when it was not.
ContactLaw make_contact_law(const config::Case& c);
ContactPair make_contact_pair(const config::Case& c);
double granule_radius(const config::Case& c);

// "FILE: key 'dotted': message" (or "case (defaults and --set)" without a file),
// for checks across keys that the schema cannot express.
io::InputError case_error(const config::Case& c, std::string_view dotted, std::string_view message);

}  // namespace greenbody::dem
