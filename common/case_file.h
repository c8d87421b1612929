#pragma once
// Case files: TOML, one format for all three tools, read against a strict schema
// (DESIGN.md, "Case files").
//
// Each tool describes its case in code, once:
//
//   Schema s("greenbody-fem");
//   s.table("geometry", "The granule and its mesh")
//    .real("radius_m", 50e-6, "m", "granule radius R", Range::above(0))
//    .integer("refinement", 3, "global mesh refinement level", Range::between(0, 8));
//
// and that description is the single source of the defaults, of the validation
// and of the documentation (--print-defaults). A case is the effective
// configuration: defaults, then the file, then --set overrides. Anything the
// schema does not know, a wrong type or a value out of range is an
// io::InputError naming the file, line, column and key, and saying how to fix
// it; all errors of a file are reported together, one per line.
//
// toml++ is an implementation detail of case_file.cpp (it is heavy to compile).
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace greenbody::config {

// Allowed interval of a real (or integer) value; unbounded by default.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;

  static Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }

  bool contains(double x) const;
  // The condition in words, with `name` as the variable: "0 < h_max_over_R <= 0.5".
  std::string describe(std::string_view name) const;
  bool unbounded() const;
};

enum class Kind { real, integer, boolean, string, real_list, string_list };
// The alternatives are in the order of Kind: Kind(value.index()) is the value's kind.
using Value = std::variant<double, long, bool, std::string, std::vector<double>, std::vector<std::string>>;

struct KeySpec {
  std::string name;  // within its table
  Kind kind;
  Value default_value;
  std::string unit;  // reals only; "" = dimensionless or not a quantity
  std::string doc;
  Range range;                       // real, integer, real_list
  std::vector<std::string> choices;  // string, string_list; empty = any string
};

struct TableSpec {
  std::string name;  // dotted for nested tables: "stage.fill"
  std::string doc;
  std::vector<KeySpec> keys;
};

// The description of one tool's case file. Mistakes in the schema itself (a key
// before any table, a duplicate, a default outside its range) are programming
// errors: std::logic_error.
class Schema {
 public:
  explicit Schema(std::string tool);

  Schema& table(std::string name, std::string doc);
  // Keys go into the most recent table.
  Schema& real(std::string key, double def, std::string unit, std::string doc, Range r = {});
  Schema& integer(std::string key, long def, std::string doc, Range r = {});
  Schema& boolean(std::string key, bool def, std::string doc);
  Schema& string(std::string key, std::string def, std::string doc, std::vector<std::string> choices = {});
  Schema& real_list(std::string key, std::vector<double> def, std::string unit, std::string doc, Range r = {});
  Schema& string_list(std::string key, std::vector<std::string> def, std::string doc,
                      std::vector<std::string> choices = {});

  const std::string& tool() const { return tool_; }
  const std::vector<TableSpec>& tables() const { return tables_; }
  const TableSpec* find_table(std::string_view name) const;
  const KeySpec* find_key(std::string_view dotted) const;  // "table.key"

 private:
  Schema& add(KeySpec key);
  std::string tool_;
  std::vector<TableSpec> tables_;
};

// A validated, effective configuration. The accessors take the dotted name
// ("loading.h_max_over_R"); asking for a key the schema lacks, or with the wrong
// type, is a programming error (std::logic_error).
class Case {
 public:
  double real(std::string_view dotted) const;
  long integer(std::string_view dotted) const;
  bool boolean(std::string_view dotted) const;
  const std::string& string(std::string_view dotted) const;
  const std::vector<double>& real_list(std::string_view dotted) const;
  const std::vector<std::string>& string_list(std::string_view dotted) const;

  // Given in the file or by --set (even if equal to the default).
  bool was_set(std::string_view dotted) const;

  // The effective configuration as a commented TOML file (doc, unit and allowed
  // values above every key) that loads back to an equal Case. Independent of
  // where the case came from, so equal configurations give equal text.
  std::string to_toml() const;
  std::string sha256() const;  // of to_toml(): provenance and caching

  const std::filesystem::path& source() const { return source_; }  // empty: defaults only
  const Schema& schema() const { return schema_; }

 private:
  friend class CaseBuilder;  // case_file.cpp: fills a Case while validating
  explicit Case(Schema schema) : schema_(std::move(schema)) {}
  const Value& value(std::string_view dotted, Kind kind) const;

  Schema schema_;
  std::map<std::string, Value, std::less<>> values_;
  std::set<std::string, std::less<>> set_by_user_;
  std::filesystem::path source_;
};

Case defaults(const Schema& schema);
// `overrides` are "table.key=value" strings (--set); the value is a TOML value,
// or, for string keys, also a bare word (--set material.model=j2).
Case load(const Schema& schema, const std::filesystem::path& file,
          const std::vector<std::string>& overrides = {});
// `name` stands for the file in messages and becomes source().
Case from_string(const Schema& schema, std::string_view toml, std::string_view name,
                 const std::vector<std::string>& overrides = {});

// For --print-defaults: every table and key, documented, as TOML that loads back
// to defaults(schema).
std::string documented_defaults(const Schema& schema);

// A path given in a case file is relative to that file's folder (so a case runs
// from any working directory): `path` under case_file's folder. An absolute or
// empty path, or any path of a case without a file (case_file empty: defaults
// and --set, relative to the working directory), is returned as given.
std::filesystem::path resolve_relative_to(const std::filesystem::path& case_file, const std::filesystem::path& path);

}  // namespace greenbody::config
