// Fuzzes the strict CSV reader with the plate-test columns (text + ranged
// reals). Any input must give a table or an io::InputError naming a line.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/csv.h"
#include "common/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using greenbody::io::ColumnSpec;
  namespace config = greenbody::config;
  static const std::vector<ColumnSpec> columns = {
      ColumnSpec::text("test_id"), ColumnSpec::real("granule_diameter_m", config::Range::above(0)),
      ColumnSpec::real("approach_m", config::Range::at_least(0)),
      ColumnSpec::real("force_N", config::Range::at_least(0))};
  try {
    const auto table =
        greenbody::io::parse_csv(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.csv", columns);
    for (const double d : table.real("granule_diameter_m"))
      if (!(d > 0)) __builtin_trap();  // the range check let a bad value through
  } catch (const greenbody::io::InputError& e) {
    if (std::string_view(e.what()).find("fuzz.csv") == std::string_view::npos) __builtin_trap();  // must name the file
  }
  return 0;
}
