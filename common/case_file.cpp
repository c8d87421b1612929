#include "common/case_file.h"

#include "common/json.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "common/errors.h"
#include "common/sha256.h"

namespace greenbody::config {
namespace {

// ------------------------------------------------------------------ text helpers

std::string join(const std::vector<std::string>& items, std::string_view separator) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += separator;
    out += item;
  }
  return out;
}

std::string in_quotes(std::string_view s) { return "\"" + std::string(s) + "\""; }

std::vector<std::string> in_quotes_all(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const auto& item : items) out.push_back(in_quotes(item));
  return out;
}

std::string dotted_name(std::string_view table, std::string_view key) {
  return table.empty() ? std::string(key) : std::string(table) + "." + std::string(key);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Shortest text that reads back as the same double ("0.3", not "0.29999999999999999").
std::string shortest(double x) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, x).ptr;
  return std::string(buffer, end);
}

// A TOML float literal: "1" would read back as an integer, so write "1.0".
std::string toml_real(double x) {
  std::string s = shortest(x);
  if (s.find_first_not_of("-0123456789") == std::string::npos) s += ".0";
  return s;
}

// JSON's string escapes are TOML's basic-string escapes.
std::string toml_string(std::string_view s) { return io::json_quote(s); }

template <class T, class Format>
std::string toml_array(const std::vector<T>& items, Format format) {
  std::vector<std::string> texts;
  for (const auto& item : items) texts.push_back(format(item));
  return "[" + join(texts, ", ") + "]";
}

std::string toml_value(const Value& value) {
  switch (static_cast<Kind>(value.index())) {
    case Kind::real: return toml_real(std::get<double>(value));
    case Kind::integer: return std::to_string(std::get<long>(value));
    case Kind::boolean: return std::get<bool>(value) ? "true" : "false";
    case Kind::string: return toml_string(std::get<std::string>(value));
    case Kind::real_list: return toml_array(std::get<std::vector<double>>(value), toml_real);
    case Kind::string_list: return toml_array(std::get<std::vector<std::string>>(value), toml_string);
  }
  return {};
}

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::real: return "a real number";
    case Kind::integer: return "an integer";
    case Kind::boolean: return "a boolean (true or false)";
    case Kind::string: return "a string";
    case Kind::real_list: return "an array of real numbers";
    case Kind::string_list: return "an array of strings";
  }
  return "";
}

// What the user wrote, for "expected X, found Y".
std::string describe(const toml::node& node) {
  if (auto s = node.as_string()) return "a string (" + toml_string(s->get()) + ")";
  if (auto i = node.as_integer()) return "an integer (" + std::to_string(i->get()) + ")";
  if (auto x = node.as_floating_point()) return "a real number (" + toml_real(x->get()) + ")";
  if (auto b = node.as_boolean()) return b->get() ? "a boolean (true)" : "a boolean (false)";
  if (node.is_array()) return "an array";
  if (node.is_table()) return "a table";
  return "a date/time";
}

// Case-insensitive Levenshtein distance, to suggest the key the user meant.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      const std::size_t next = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = row[j];
      row[j] = next;
    }
  }
  return row[b.size()];
}

// "Did you mean 'x'? " when a candidate is close enough to be a typo, else "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates,
                         bool quote_as_toml_string = false) {
  const std::size_t tolerance = std::max<std::size_t>(2, word.size() / 3);
  const std::string* best = nullptr;
  std::size_t best_distance = tolerance + 1;
  for (const auto& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = &candidate;
    }
  }
  if (!best) return "";
  return "Did you mean " + (quote_as_toml_string ? in_quotes(*best) : "'" + *best + "'") + "? ";
}

bool is_bare_key(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

// ------------------------------------------------------------------ value checks
// Shared by the schema (are the defaults valid?) and the validation of user input.

struct Defect {
  std::string what, fix;  // empty `what`: no defect
};

Defect defect_of(const KeySpec& spec, double x) {
  if (!std::isfinite(x)) return {shortest(x) + " is not allowed", "Give a finite number."};
  if (!spec.range.contains(x)) {
    return {shortest(x) + " is out of range", "Use a value with " + spec.range.describe(spec.name) + "."};
  }
  return {};
}

Defect defect_of(const KeySpec& spec, const std::string& s) {
  if (spec.choices.empty() || std::find(spec.choices.begin(), spec.choices.end(), s) != spec.choices.end()) {
    return {};
  }
  return {in_quotes(s) + " is not one of the choices",
          did_you_mean(s, spec.choices, true) + "Use one of: " + join(in_quotes_all(spec.choices), ", ") + "."};
}

std::vector<std::string> key_names(const TableSpec& table) {
  std::vector<std::string> names;
  for (const auto& key : table.keys) names.push_back(key.name);
  return names;
}

std::vector<std::string> table_names(const Schema& schema, bool bracketed) {
  std::vector<std::string> names;
  for (const auto& table : schema.tables()) names.push_back(bracketed ? "[" + table.name + "]" : table.name);
  return names;
}

// A table of the schema, or a parent of one ("stage" of "stage.fill").
bool is_table_or_parent(const Schema& schema, std::string_view path) {
  return std::any_of(schema.tables().begin(), schema.tables().end(), [&](const TableSpec& t) {
    return t.name == path || (t.name.size() > path.size() && t.name.compare(0, path.size(), path) == 0 &&
                              t.name[path.size()] == '.');
  });
}

}  // namespace

// ------------------------------------------------------------------ Range

bool Range::contains(double x) const {
  const bool above_min = min_exclusive ? x > min : x >= min;
  const bool below_max = max_exclusive ? x < max : x <= max;
  return above_min && below_max;
}

bool Range::unbounded() const { return std::isinf(min) && std::isinf(max); }

std::string Range::describe(std::string_view name) const {
  const std::string n(name);
  const std::string lower = min_exclusive ? " < " : " <= ";
  const std::string upper = max_exclusive ? " < " : " <= ";
  const bool has_min = !std::isinf(min), has_max = !std::isinf(max);
  if (has_min && has_max) return shortest(min) + lower + n + upper + shortest(max);
  if (has_min) return n + (min_exclusive ? " > " : " >= ") + shortest(min);
  if (has_max) return n + upper + shortest(max);
  return "any " + n;
}

// ------------------------------------------------------------------ Schema

Schema::Schema(std::string tool) : tool_(std::move(tool)) {}

const TableSpec* Schema::find_table(std::string_view name) const {
  for (const auto& table : tables_) {
    if (table.name == name) return &table;
  }
  return nullptr;
}

const KeySpec* Schema::find_key(std::string_view dotted) const {
  const auto dot = dotted.rfind('.');
  if (dot == std::string_view::npos) return nullptr;
  const TableSpec* table = find_table(dotted.substr(0, dot));
  if (!table) return nullptr;
  for (const auto& key : table->keys) {
    if (key.name == dotted.substr(dot + 1)) return &key;
  }
  return nullptr;
}

Schema& Schema::table(std::string name, std::string doc) {
  std::string_view rest = name;
  for (auto dot = rest.find('.'); ; dot = rest.find('.')) {
    if (!is_bare_key(rest.substr(0, dot))) throw std::logic_error("schema " + tool_ + ": bad table name '" + name + "'");
    if (dot == std::string_view::npos) break;
    rest.remove_prefix(dot + 1);
  }
  if (find_table(name)) throw std::logic_error("schema " + tool_ + ": table [" + name + "] defined twice");
  if (find_key(name)) throw std::logic_error("schema " + tool_ + ": table [" + name + "] is also a key");
  tables_.push_back({std::move(name), std::move(doc), {}});
  return *this;
}

Schema& Schema::add(KeySpec key) {
  if (tables_.empty()) throw std::logic_error("schema " + tool_ + ": key '" + key.name + "' before any table");
  TableSpec& table = tables_.back();
  const std::string dotted = dotted_name(table.name, key.name);
  const auto fail = [&](const std::string& why) { throw std::logic_error("schema " + tool_ + ": key '" + dotted + "': " + why); };
  if (!is_bare_key(key.name)) fail("not a bare TOML key");
  if (find_key(dotted)) fail("defined twice");
  if (find_table(dotted)) fail("is also a table");
  if (key.range.min > key.range.max) fail("empty range");

  // The defaults must pass the checks a user's value would.
  std::vector<Defect> defects;
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::string>) {
          defects.push_back(defect_of(key, v));
        } else if constexpr (std::is_same_v<T, long>) {
          defects.push_back(defect_of(key, static_cast<double>(v)));
        } else if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<std::string>>) {
          for (const auto& item : v) defects.push_back(defect_of(key, item));
        }
      },
      key.default_value);
  for (const auto& d : defects) {
    if (!d.what.empty()) fail("default " + d.what);
  }
  table.keys.push_back(std::move(key));
  return *this;
}

Schema& Schema::real(std::string key, double def, std::string unit, std::string doc, Range r) {
  return add({std::move(key), Kind::real, def, std::move(unit), std::move(doc), r, {}});
}
Schema& Schema::integer(std::string key, long def, std::string doc, Range r) {
  return add({std::move(key), Kind::integer, def, "", std::move(doc), r, {}});
}
Schema& Schema::boolean(std::string key, bool def, std::string doc) {
  return add({std::move(key), Kind::boolean, def, "", std::move(doc), {}, {}});
}
Schema& Schema::string(std::string key, std::string def, std::string doc, std::vector<std::string> choices) {
  return add({std::move(key), Kind::string, std::move(def), "", std::move(doc), {}, std::move(choices)});
}
Schema& Schema::real_list(std::string key, std::vector<double> def, std::string unit, std::string doc, Range r) {
  return add({std::move(key), Kind::real_list, std::move(def), std::move(unit), std::move(doc), r, {}});
}
Schema& Schema::string_list(std::string key, std::vector<std::string> def, std::string doc,
                            std::vector<std::string> choices) {
  return add({std::move(key), Kind::string_list, std::move(def), "", std::move(doc), {}, std::move(choices)});
}

// ------------------------------------------------------------------ Case

const Value& Case::value(std::string_view dotted, Kind kind) const {
  const auto it = values_.find(dotted);
  if (it == values_.end()) {
    throw std::logic_error("case of " + schema_.tool() + " has no key '" + std::string(dotted) + "'");
  }
  // Value's alternatives are declared in the order of Kind.
  if (static_cast<Kind>(it->second.index()) != kind) {
    throw std::logic_error("case key '" + std::string(dotted) + "' is " + kind_name(static_cast<Kind>(it->second.index())) +
                           ", asked for " + kind_name(kind));
  }
  return it->second;
}

double Case::real(std::string_view k) const { return std::get<double>(value(k, Kind::real)); }
long Case::integer(std::string_view k) const { return std::get<long>(value(k, Kind::integer)); }
bool Case::boolean(std::string_view k) const { return std::get<bool>(value(k, Kind::boolean)); }
const std::string& Case::string(std::string_view k) const { return std::get<std::string>(value(k, Kind::string)); }
const std::vector<double>& Case::real_list(std::string_view k) const {
  return std::get<std::vector<double>>(value(k, Kind::real_list));
}
const std::vector<std::string>& Case::string_list(std::string_view k) const {
  return std::get<std::vector<std::string>>(value(k, Kind::string_list));
}

bool Case::was_set(std::string_view dotted) const {
  if (!schema_.find_key(dotted)) {
    throw std::logic_error("case of " + schema_.tool() + " has no key '" + std::string(dotted) + "'");
  }
  return set_by_user_.count(dotted) > 0;
}

std::string Case::to_toml() const {
  std::ostringstream out;
  out << "# " << schema_.tool() << " case file. Above each key: unit, meaning and allowed values.\n"
      << "# All quantities are in SI units.\n";
  for (const auto& table : schema_.tables()) {
    out << "\n";
    if (!table.doc.empty()) out << "# " << table.doc << "\n";
    out << "[" << table.name << "]\n";
    for (const auto& key : table.keys) {
      std::string comment = key.unit.empty() ? key.doc : key.unit + " — " + key.doc;
      if (!key.range.unbounded()) comment += " [" + key.range.describe(key.name) + "]";
      if (!key.choices.empty()) comment += " [one of: " + join(in_quotes_all(key.choices), ", ") + "]";
      for (std::size_t at = comment.find('\n'); at != std::string::npos; at = comment.find('\n', at + 3)) {
        comment.replace(at, 1, "\n# ");  // multi-line docs stay comments
      }
      out << "# " << comment << "\n" << key.name << " = " << toml_value(values_.at(dotted_name(table.name, key.name))) << "\n";
    }
  }
  return out.str();
}

std::string Case::sha256() const { return io::sha256_hex(to_toml()); }

// ------------------------------------------------------------------ validation

// Builds a Case: starts from the defaults, applies a TOML document and then the
// overrides, and collects every problem so that the user can fix them all at once.
class CaseBuilder {
 public:
  CaseBuilder(const Schema& schema, std::string_view name) : case_(schema), name_(name) {
    case_.source_ = std::string(name);
    for (const auto& table : schema.tables()) {
      for (const auto& key : table.keys) case_.values_[dotted_name(table.name, key.name)] = key.default_value;
    }
  }

  void apply_document(std::string_view toml) {
    toml::table root;
    try {
      root = toml::parse(toml, name_);
    } catch (const toml::parse_error& e) {
      add(e.source(), "TOML syntax error", std::string(e.description()),
          "Fix the syntax at this position (strings need quotes, each key once per table).");
      return;
    }
    walk(root, "");
  }

  // Problems of an override are reported as "--set TEXT", after those of the file.
  void apply_override(const std::string& text) {
    fixed_where_ = "--set " + text;
    check_override(text);
    fixed_where_.clear();
  }

  Case finish() {
    if (problems_.empty()) return std::move(case_);
    // toml++ iterates tables in key order; report in the order of the file.
    std::stable_sort(problems_.begin(), problems_.end(),
                     [](const Problem& a, const Problem& b) { return a.order < b.order; });
    std::vector<std::string> lines;
    for (const auto& p : problems_) lines.push_back(p.text);
    throw io::InputError(join(lines, "\n"));
  }

 private:
  struct Problem {
    using Order = std::pair<toml::source_index, toml::source_index>;  // line, column; overrides last
    Order order;
    std::string text;
  };

  void check_override(const std::string& text) {
    const auto eq = text.find('=');
    if (eq == std::string::npos) {
      add({}, "override", "missing '='", "Write --set table.key=value, e.g. --set " + example() + ".");
      return;
    }
    const std::string dotted(trim(std::string_view(text).substr(0, eq)));
    const std::string raw(trim(std::string_view(text).substr(eq + 1)));
    const KeySpec* spec = case_.schema_.find_key(dotted);
    if (!spec) {
      std::vector<std::string> all;
      for (const auto& t : case_.schema_.tables()) {
        for (const auto& k : t.keys) all.push_back(dotted_name(t.name, k.name));
      }
      add({}, "key '" + dotted + "'", "unknown key",
          did_you_mean(dotted, all) + "--print-defaults lists every key.");
      return;
    }
    // The value is a TOML value; a string key also takes a bare word, so that
    // `--set material.model=j2` needs no shell-quoted quotes.
    std::optional<toml::table> parsed;
    try {
      parsed = toml::parse("v = " + raw);
      if (parsed->size() != 1) parsed.reset();  // "1\nw = 2": more than one value
    } catch (const toml::parse_error&) {
    }
    if (spec->kind == Kind::string && !(parsed && (*parsed)["v"].is_string())) parsed = toml::table{{"v", raw}};
    if (!parsed) {
      add({}, "key '" + dotted + "'", "'" + raw + "' is not a valid value",
          "Give " + std::string(kind_name(spec->kind)) + ", e.g. --set " + dotted + "=" + toml_value(spec->default_value) + ".");
      return;
    }
    assign(*spec, dotted, *parsed->get("v"));
  }

  // Walks the document against the schema; `prefix` is the dotted path of `table`.
  void walk(const toml::table& table, const std::string& prefix) {
    const Schema& schema = case_.schema_;
    for (auto&& [key, node] : table) {
      const std::string path = dotted_name(prefix, key.str());
      if (const KeySpec* spec = schema.find_key(path); spec && schema.find_table(prefix)) {
        assign(*spec, path, node);
      } else if (is_table_or_parent(schema, path)) {
        if (const auto* sub = node.as_table()) {
          walk(*sub, path);
        } else {
          add(node.source(), "table '" + path + "'", "expected a table, found " + describe(node),
              "Write it as a [" + path + "] section.");
        }
      } else if (const TableSpec* spec_table = schema.find_table(prefix)) {
        std::string hint = did_you_mean(key.str(), key_names(*spec_table));
        if (hint.empty()) hint = home_of(key.str());
        add(key.source(), "key '" + path + "'", "unknown key",
            hint + "The keys of [" + prefix + "] are: " + join(key_names(*spec_table), ", ") + ".");
      } else if (node.is_table()) {
        add(key.source(), "table '" + path + "'", "unknown table",
            did_you_mean(path, table_names(schema, false)) + "The tables are: " + join(table_names(schema, true), ", ") + ".");
      } else {
        std::string hint = home_of(key.str());
        if (hint.empty()) hint = "The tables are: " + join(table_names(schema, true), ", ") + ".";
        add(key.source(), "key '" + path + "'", "not inside a known table", hint);
      }
    }
  }

  // A key in the wrong table is a common slip: "It belongs in [geometry]. ", or "".
  std::string home_of(std::string_view key) const {
    for (const auto& t : case_.schema_.tables()) {
      for (const auto& k : t.keys) {
        if (k.name == key) return "It belongs in [" + t.name + "]. ";
      }
    }
    return "";
  }

  void assign(const KeySpec& spec, const std::string& dotted, const toml::node& node) {
    if (auto value = convert(spec, dotted, node)) case_.values_[dotted] = std::move(*value);
    case_.set_by_user_.insert(dotted);
  }

  std::optional<Value> convert(const KeySpec& spec, const std::string& dotted, const toml::node& node) {
    switch (spec.kind) {
      case Kind::real:
        if (auto x = real(spec, dotted, node)) return Value{*x};
        return std::nullopt;
      case Kind::integer:
        if (auto i = node.as_integer()) {
          if (!accept(defect_of(spec, static_cast<double>(i->get())), dotted, node)) return std::nullopt;
          return Value{long{i->get()}};
        }
        break;
      case Kind::boolean:
        if (auto b = node.as_boolean()) return Value{b->get()};
        break;
      case Kind::string:
        if (auto s = node.as_string()) return string(spec, dotted, *s);
        break;
      case Kind::real_list:
      case Kind::string_list:
        if (auto array = node.as_array()) return list(spec, dotted, *array);
        break;
    }
    wrong_type(spec, dotted, node, kind_name(spec.kind));
    return std::nullopt;
  }

  std::optional<double> real(const KeySpec& spec, const std::string& subject, const toml::node& node) {
    std::optional<double> x;
    if (auto f = node.as_floating_point()) x = f->get();
    if (auto i = node.as_integer()) x = static_cast<double>(i->get());  // 1 for 1.0 is fine
    if (!x) {
      wrong_type(spec, subject, node, "a real number");
      return std::nullopt;
    }
    if (!accept(defect_of(spec, *x), subject, node)) return std::nullopt;
    return x;
  }

  std::optional<Value> string(const KeySpec& spec, const std::string& subject, const toml::value<std::string>& s) {
    if (!accept(defect_of(spec, s.get()), subject, s)) return std::nullopt;
    return Value{s.get()};
  }

  std::optional<Value> list(const KeySpec& spec, const std::string& dotted, const toml::array& array) {
    std::vector<double> reals;
    std::vector<std::string> strings;
    bool ok = true;
    for (std::size_t i = 0; i < array.size(); ++i) {
      const toml::node& item = *array.get(i);
      const std::string subject = dotted + "[" + std::to_string(i) + "]";
      if (spec.kind == Kind::real_list) {
        if (auto x = real(spec, subject, item)) reals.push_back(*x); else ok = false;
      } else if (auto s = item.as_string()) {
        if (string(spec, subject, *s)) strings.push_back(s->get()); else ok = false;
      } else {
        wrong_type(spec, subject, item, "a string");
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    if (spec.kind == Kind::real_list) return Value{std::move(reals)};
    return Value{std::move(strings)};
  }

  // Reports `defect` if there is one; true if the value is fine.
  bool accept(const Defect& defect, const std::string& subject, const toml::node& node) {
    if (defect.what.empty()) return true;
    add(node.source(), "key '" + subject + "'", defect.what, defect.fix);
    return false;
  }

  void wrong_type(const KeySpec& spec, const std::string& subject, const toml::node& node, const char* expected) {
    add(node.source(), "key '" + subject + "'", std::string("expected ") + expected + ", found " + describe(node),
        "Write e.g. " + spec.name + " = " + toml_value(spec.default_value) + ".");
  }

  std::string example() const {
    for (const auto& t : case_.schema_.tables()) {
      if (!t.keys.empty()) return dotted_name(t.name, t.keys[0].name) + "=" + toml_value(t.keys[0].default_value);
    }
    return "table.key=1";
  }

  // One problem, located at FILE:LINE:COL of `region`, or at "--set ..." while an override is checked.
  void add(const toml::source_region& region, const std::string& subject, const std::string& what,
           const std::string& fix) {
    const bool in_file = fixed_where_.empty();
    const std::string where = in_file ? name_ + ":" + std::to_string(region.begin.line) + ":" +
                                            std::to_string(region.begin.column)
                                      : fixed_where_;
    constexpr auto last = std::numeric_limits<toml::source_index>::max();
    const Problem::Order order = in_file ? Problem::Order{region.begin.line, region.begin.column} : Problem::Order{last, last};
    problems_.push_back({order, where + ": " + subject + ": " + what + ". " + std::string(trim(fix))});
  }

  Case case_;
  std::string name_;
  std::string fixed_where_;
  std::vector<Problem> problems_;
};

Case defaults(const Schema& schema) { return CaseBuilder(schema, "").finish(); }

Case from_string(const Schema& schema, std::string_view toml, std::string_view name,
                 const std::vector<std::string>& overrides) {
  CaseBuilder builder(schema, name);
  builder.apply_document(toml);
  for (const auto& text : overrides) builder.apply_override(text);
  return builder.finish();
}

Case load(const Schema& schema, const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  if (std::filesystem::is_directory(file)) {
    throw io::InputError(file.string() + ": is a directory, not a case file. Give the path of a .toml file.");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw io::InputError(file.string() + ": cannot open the case file: " + std::strerror(errno) + ". Check the path.");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return from_string(schema, text.str(), file.string(), overrides);
}

std::string documented_defaults(const Schema& schema) { return defaults(schema).to_toml(); }

std::filesystem::path resolve_relative_to(const std::filesystem::path& case_file, const std::filesystem::path& path) {
  if (path.empty() || path.is_absolute() || case_file.empty()) return path;
  return case_file.parent_path() / path;
}

}  // namespace greenbody::config
