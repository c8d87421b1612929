#include "pipeline/pass_through.h"

#include <toml++/toml.h>

#include <sstream>

#include "common/errors.h"
#include "common/json.h"

namespace greenbody::pipeline {

std::string toml_real(double x) {
  std::string s = io::json_number(x);
  if (s == "null") return x != x ? "nan" : (x > 0 ? "inf" : "-inf");
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

namespace {

// One key of a documented default: the kind its value shows. An empty array
// carries no element type; the tools document string lists and real lists with
// non-empty defaults, and an empty one is taken as a string list.
void add_key(config::Schema& schema, const std::string& key, const toml::node& node, const std::string& doc,
             const std::string& dotted) {
  if (auto x = node.as_floating_point()) {
    schema.real(key, x->get(), "", doc);
  } else if (auto i = node.as_integer()) {
    schema.integer(key, static_cast<long>(i->get()), doc);
  } else if (auto b = node.as_boolean()) {
    schema.boolean(key, b->get(), doc);
  } else if (auto s = node.as_string()) {
    schema.string(key, s->get(), doc);
  } else if (auto a = node.as_array()) {
    bool all_numbers = !a->empty();
    for (const auto& e : *a) all_numbers = all_numbers && (e.is_floating_point() || e.is_integer());
    if (all_numbers) {
      std::vector<double> v;
      for (const auto& e : *a) v.push_back(e.is_integer() ? double(*e.value<int64_t>()) : *e.value<double>());
      schema.real_list(key, v, "", doc);
    } else {
      std::vector<std::string> v;
      for (const auto& e : *a) {
        if (!e.is_string()) throw io::InputError("pass-through key '" + dotted + "': an array of mixed types");
        v.push_back(*e.value<std::string>());
      }
      schema.string_list(key, v, doc);
    }
  } else {
    throw io::InputError("pass-through key '" + dotted + "' has a type the pipeline cannot pass through");
  }
}

}  // namespace

void add_prefixed_tables(config::Schema& schema, std::string_view prefix, std::string_view documented_defaults,
                         std::string_view origin) {
  toml::table root;
  try {
    root = toml::parse(documented_defaults, std::string(origin));
  } catch (const toml::parse_error& e) {
    throw io::InputError(std::string(origin) + ": its --print-defaults output does not parse as TOML: " +
                         std::string(e.description()));
  }
  // toml++ iterates a table in key order; --print-defaults of the pipeline
  // should show the tool's order and its documentation, so walk the text: a
  // "[table]" header, the "# ..." comment lines above a key, then "key = value".
  std::istringstream lines{std::string(documented_defaults)};
  std::string table, doc;
  const toml::table* node = nullptr;
  for (std::string line; std::getline(lines, line);) {
    if (line.size() > 2 && line[0] == '[' && line.back() == ']' && line[1] != '[') {
      table = line.substr(1, line.size() - 2);
      node = root.at_path(table).as_table();
      if (node) schema.table(std::string(prefix) + "." + table, doc.empty() ? "passed to [" + table + "] of " + std::string(origin) : doc);
      doc.clear();
    } else if (line.rfind("# ", 0) == 0) {
      doc += (doc.empty() ? "" : " ") + line.substr(2);
    } else if (const auto eq = line.find(" = "); node && eq != std::string::npos && line[0] != ' ') {
      const std::string key = line.substr(0, eq);
      if (const toml::node* value = node->get(key); value && !value->is_table()) {
        add_key(schema, key, *value, doc.empty() ? "see " + std::string(origin) : doc, table + "." + key);
      }
      doc.clear();
    } else {
      doc.clear();
    }
  }
}

std::string toml_value(const config::Case& c, const std::string& dotted) {
  const config::KeySpec* spec = c.schema().find_key(dotted);
  if (!spec) throw std::logic_error("pipeline: no key '" + dotted + "'");
  std::ostringstream out;
  switch (spec->kind) {
    case config::Kind::real: out << toml_real(c.real(dotted)); break;
    case config::Kind::integer: out << c.integer(dotted); break;
    case config::Kind::boolean: out << (c.boolean(dotted) ? "true" : "false"); break;
    case config::Kind::string: out << io::json_quote(c.string(dotted)); break;
    case config::Kind::real_list: {
      out << "[";
      const auto& v = c.real_list(dotted);
      for (std::size_t i = 0; i < v.size(); ++i) out << (i ? ", " : "") << toml_real(v[i]);
      out << "]";
      break;
    }
    case config::Kind::string_list: {
      out << "[";
      const auto& v = c.string_list(dotted);
      for (std::size_t i = 0; i < v.size(); ++i) out << (i ? ", " : "") << io::json_quote(v[i]);
      out << "]";
      break;
    }
  }
  return out.str();
}

std::string sub_case_toml(const config::Case& c, std::string_view prefix) {
  const std::string head = std::string(prefix) + ".";
  std::ostringstream out;
  for (const auto& table : c.schema().tables()) {
    if (table.name.compare(0, head.size(), head) != 0) continue;
    std::ostringstream keys;
    for (const auto& key : table.keys) {
      const std::string dotted = table.name + "." + key.name;
      if (c.was_set(dotted)) keys << key.name << " = " << toml_value(c, dotted) << "\n";
    }
    if (!keys.str().empty()) out << "\n[" << table.name.substr(head.size()) << "]\n" << keys.str();
  }
  return out.str();
}

}  // namespace greenbody::pipeline
