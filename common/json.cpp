#include "common/json.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace greenbody::io {

std::string json_quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

JsonObject& JsonObject::add(std::string_view key, double value) {
  members_.emplace_back(std::string(key), json_number(value));
  return *this;
}
JsonObject& JsonObject::add(std::string_view key, long value) {
  members_.emplace_back(std::string(key), std::to_string(value));
  return *this;
}
JsonObject& JsonObject::add(std::string_view key, bool value) {
  members_.emplace_back(std::string(key), value ? "true" : "false");
  return *this;
}
JsonObject& JsonObject::add(std::string_view key, std::string_view value) {
  members_.emplace_back(std::string(key), json_quote(value));
  return *this;
}
JsonObject& JsonObject::add(std::string_view key, const std::vector<double>& values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + json_number(values[i]);
  members_.emplace_back(std::string(key), s + "]");
  return *this;
}
JsonObject& JsonObject::add(std::string_view key, const JsonObject& object) {
  members_.emplace_back(std::string(key), object.str(1));
  return *this;
}

std::string JsonObject::str(int indent) const {
  const std::string pad(2 * (indent + 1), ' '), close(2 * indent, ' ');
  std::string out = "{\n";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    out += pad + json_quote(members_[i].first) + ": ";
    // Nested objects were rendered at depth 1; re-indent them to this depth.
    std::string value = members_[i].second;
    if (indent > 0) {
      std::string shifted;
      for (const char c : value) {
        shifted += c;
        if (c == '\n') shifted += std::string(2 * indent, ' ');
      }
      value = shifted;
    }
    out += value + (i + 1 < members_.size() ? ",\n" : "\n");
  }
  return out + close + "}" + (indent == 0 ? "\n" : "");
}

}  // namespace greenbody::io
