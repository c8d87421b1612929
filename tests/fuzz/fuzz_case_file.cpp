// Fuzzes the strict case-file layer with the law tester's schema (every kind of
// key: strings with choices, reals with ranges, integers, booleans, lists).
// First byte even: the input is a TOML file; odd: its lines are --set overrides.
// Any input must give a Case or an io::InputError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/case_file.h"
#include "common/errors.h"
#include "dem/cli/commands.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const greenbody::config::Schema schema = greenbody::dem::law_test_schema();
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] % 2 == 0) {
      const auto c = greenbody::config::from_string(schema, text, "fuzz.toml");
      // What was accepted must print and load back to the same configuration.
      const auto again = greenbody::config::from_string(schema, c.to_toml(), "again.toml");
      if (again.sha256() != c.sha256()) __builtin_trap();
    } else {
      std::vector<std::string> overrides;
      std::size_t start = 0;
      for (std::size_t i = 0; i <= text.size(); ++i)
        if (i == text.size() || text[i] == '\n') overrides.push_back(text.substr(start, i - start)), start = i + 1;
      greenbody::config::from_string(schema, "", "fuzz.toml", overrides);
    }
  } catch (const greenbody::io::InputError&) {
  }
  return 0;
}
