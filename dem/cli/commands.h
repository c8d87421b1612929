#pragma once
// The subcommands of greenbody-dem that exist so far. Each has a schema (its
// case file) and a run function writing into an output directory.
#include <string>

#include "common/atomic_file.h"
#include "common/case_file.h"

namespace greenbody::dem {

// law-test: drive one contact through [program] and record the response.
config::Schema law_test_schema();
int run_law_test(const config::Case& c, const io::OutputDir& out, const std::string& command);

// law-table: sample the [law] of the case (an analytic preset) onto the
// tables of a contact_law.h5, the file a tabulated law reads.
config::Schema law_table_schema();
int run_law_table(const config::Case& c, const io::OutputDir& out, const std::string& command);

}  // namespace greenbody::dem
