#pragma once
// A small writer for the flat-ish JSON summaries the tools write
// (summary.json): keys in insertion order, numbers in shortest round-trip
// form, non-finite numbers as null (JSON has no NaN).
#include <string>
#include <string_view>
#include <vector>

namespace greenbody::io {

class JsonObject {
 public:
  JsonObject& add(std::string_view key, double value);
  JsonObject& add(std::string_view key, long value);
  JsonObject& add(std::string_view key, int value) { return add(key, static_cast<long>(value)); }
  JsonObject& add(std::string_view key, bool value);
  JsonObject& add(std::string_view key, std::string_view value);
  JsonObject& add(std::string_view key, const char* value) { return add(key, std::string_view(value)); }
  JsonObject& add(std::string_view key, const std::vector<double>& values);
  JsonObject& add(std::string_view key, const JsonObject& object);
  std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> members_;  // key, encoded value
};

// A double-quoted string with every control character escaped: valid JSON and
// a valid TOML basic string alike (case_file.cpp writes TOML with it).
std::string json_quote(std::string_view text);
std::string json_number(double value);

}  // namespace greenbody::io
