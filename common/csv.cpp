#include "common/csv.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "common/errors.h"

namespace greenbody::io {
namespace {

constexpr std::size_t max_reported = 20;  // a broken export can fail on every line

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

std::string header_of(const std::vector<ColumnSpec>& columns) {
  std::string out;
  for (const auto& c : columns) out += (out.empty() ? "" : ",") + c.name;
  return out;
}

std::string shortest(double x) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
}

// What is wrong with one field, "" if nothing; `value` receives the number.
std::string field_defect(const ColumnSpec& column, std::string_view field, double& value) {
  if (column.kind == ColumnSpec::Kind::text) {
    if (field.empty()) return "empty value. Give a value in every field";
    if (column.choices.empty() ||
        std::find(column.choices.begin(), column.choices.end(), field) != column.choices.end()) {
      return "";
    }
    std::string list;
    for (const auto& c : column.choices) list += (list.empty() ? "" : ", ") + c;
    return "'" + std::string(field) + "' is not one of the choices. Use one of: " + list;
  }
  if (field.empty()) return "empty value. Give a number in every field";
  std::string_view digits = field;
  if (digits.front() == '+') digits.remove_prefix(1);  // from_chars does not take a '+'
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range) return "'" + std::string(field) + "' overflows a double. Check the value";
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    return "'" + std::string(field) + "' is not a number. Write a decimal number such as 0.0012 or 1.2e-3";
  }
  if (!std::isfinite(value)) return std::string(field) + " is not allowed. Give a finite number or remove the row";
  if (!column.range.contains(value)) {
    return shortest(value) + " is out of range. Use a value with " + column.range.describe(column.name);
  }
  return "";
}

}  // namespace

// ------------------------------------------------------------------ CsvTable

std::size_t CsvTable::index_of(std::string_view column, ColumnSpec::Kind kind) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i].name != column) continue;
    if (columns_[i].kind != kind) {
      throw std::logic_error("CSV column '" + std::string(column) + "' of " + source_.string() +
                             " asked for as the wrong kind");
    }
    return i;
  }
  throw std::logic_error("CSV " + source_.string() + " has no column '" + std::string(column) + "'");
}

const std::vector<double>& CsvTable::real(std::string_view column) const {
  return reals_[index_of(column, ColumnSpec::Kind::real)];
}

const std::vector<std::string>& CsvTable::text(std::string_view column) const {
  return texts_[index_of(column, ColumnSpec::Kind::text)];
}

std::string CsvTable::where(std::size_t row) const {
  return source_.string() + ":" + std::to_string(lines_.at(row));
}

CsvTable parse_csv(std::string_view text, std::string_view name, const std::vector<ColumnSpec>& expected,
                   TrailingColumns trailing) {
  CsvTable table;
  table.source_ = std::string(name);
  table.columns_ = expected;
  table.reals_.resize(expected.size());
  table.texts_.resize(expected.size());
  const std::string file(name);
  const std::string header = header_of(expected);

  std::vector<std::string> problems;
  std::size_t suppressed = 0;
  const auto report = [&](std::size_t line, const std::string& message) {
    if (problems.size() < max_reported) {
      problems.push_back(file + ":" + std::to_string(line) + ": " + message + ".");
    } else {
      ++suppressed;
    }
  };

  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // byte-order mark of spreadsheet exports
  bool have_header = false;
  std::size_t header_line = 1;
  std::size_t columns = expected.size();  // fields per row: the header's
  std::size_t line_number = 0;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim(line).empty() || trim(line).front() == '#') continue;
    const std::vector<std::string_view> fields = split_fields(line);

    if (!have_header) {
      have_header = true;
      header_line = line_number;
      if (trailing == TrailingColumns::ignored) columns = std::max(fields.size(), expected.size());
      for (std::size_t i = 0; i < std::max(fields.size(), expected.size()); ++i) {
        std::string message;
        if (i >= fields.size()) {
          message = "column '" + expected[i].name + "': missing";
        } else if (i >= expected.size()) {
          if (trailing == TrailingColumns::ignored) continue;
          message = "column '" + std::string(fields[i]) + "': not expected (extra column)";
        } else if (fields[i] != expected[i].name) {
          message = "column '" + std::string(fields[i]) + "': expected '" + expected[i].name + "' as column " +
                    std::to_string(i + 1);
        } else {
          continue;
        }
        // Later columns are misaligned by the first mistake: report that one only.
        report(line_number, message + ". The header must be: " + header);
        throw InputError(problems.front());
      }
      continue;
    }

    if (fields.size() != columns) {
      report(line_number, std::to_string(fields.size()) + " fields, expected " + std::to_string(columns) +
                              ". Each row needs: " + header);
      continue;
    }
    bool row_ok = true;
    std::vector<double> numbers(expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const std::string defect = field_defect(expected[i], fields[i], numbers[i]);
      if (!defect.empty()) {
        report(line_number, "column '" + expected[i].name + "': " + defect);
        row_ok = false;
      }
    }
    if (!row_ok) continue;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      if (expected[i].kind == ColumnSpec::Kind::real) {
        table.reals_[i].push_back(numbers[i]);
      } else {
        table.texts_[i].emplace_back(fields[i]);
      }
    }
    table.lines_.push_back(line_number);
  }

  if (!have_header) {
    throw InputError(file + ":1: empty file (no header). The first line must be the header: " + header + ".");
  }
  if (problems.empty() && table.lines_.empty()) {
    report(header_line, "no data rows after the header. Add at least one row");
  }
  if (!problems.empty()) {
    std::string message;
    for (const auto& p : problems) message += (message.empty() ? "" : "\n") + p;
    if (suppressed > 0) message += "\n" + file + ": ... and " + std::to_string(suppressed) + " more problems.";
    throw InputError(message);
  }
  return table;
}

CsvTable read_csv(const std::filesystem::path& file, const std::vector<ColumnSpec>& expected,
                  TrailingColumns trailing) {
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file)) {
    throw InputError(file.string() + ": cannot open the CSV file: " +
                     (in ? std::string("is a directory") : std::strerror(errno)) + ". Check the path.");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_csv(text.str(), file.string(), expected, trailing);
}

// ------------------------------------------------------------------ CsvWriter

CsvWriter::CsvWriter(std::filesystem::path target, std::vector<std::string> header)
    : file_(std::move(target)), columns_(header.size()) {
  std::string line;
  for (const auto& name : header) line += (line.empty() ? "" : ",") + name;
  file_.stream() << line << '\n';
}

void CsvWriter::comment(std::string_view text) {
  if (text.find('\n') != std::string_view::npos) {
    throw std::invalid_argument("CSV comment for " + file_.target().string() + " contains a line break");
  }
  file_.stream() << "# " << text << '\n';
}

void CsvWriter::row(std::initializer_list<CsvCell> cells) {
  if (cells.size() != columns_) {
    throw std::invalid_argument("CSV row for " + file_.target().string() + " has " + std::to_string(cells.size()) +
                                " cells, the header " + std::to_string(columns_));
  }
  std::ostream& out = file_.stream();
  bool first = true;
  for (const CsvCell& cell : cells) {
    if (!first) out << ',';
    first = false;
    if (cell.is_number_) {
      out << shortest(cell.number_);
      continue;
    }
    // What read_csv could not read back.
    if (cell.text_.empty() || cell.text_.find_first_of(",\r\n") != std::string_view::npos ||
        cell.text_.front() == '#' || trim(cell.text_).size() != cell.text_.size()) {
      throw std::invalid_argument("CSV cell '" + std::string(cell.text_) + "' for " + file_.target().string() +
                                  " is empty, has a comma, a line break, surrounding spaces or a leading '#'");
    }
    out << cell.text_;
  }
  out << '\n';
}

}  // namespace greenbody::io
