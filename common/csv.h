#pragma once
// The CSV tables the tools exchange (DESIGN.md, "Files that the tools exchange"):
// granule tests `test_id,granule_diameter_m,approach_m,force_N`, FE curves
// `h_m,F_N,a_m,phase`, ...
//
// Reading is strict, because these tables feed fits whose results nobody can
// check by eye: the header must be exactly the expected columns in order, every
// row must have every field, numbers must be finite and in range. Each problem
// is an io::InputError line `FILE:LINE: column 'x': what. How to fix.`
// Tolerated: lines starting with '#' (comments), blank lines, CRLF line ends,
// a UTF-8 byte-order mark, spaces around fields. Not supported: quoted fields
// (no field of these tables needs a comma).
//
// Writing goes through AtomicFile and prints every number in the shortest form
// that reads back to the same double.
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "common/atomic_file.h"
#include "common/case_file.h"  // config::Range

namespace greenbody::io {

struct ColumnSpec {
  enum class Kind { real, text };
  std::string name;
  Kind kind = Kind::real;
  config::Range range;               // real columns
  std::vector<std::string> choices;  // text columns; empty = any text

  static ColumnSpec real(std::string name, config::Range range = {}) {
    return {std::move(name), Kind::real, range, {}};
  }
  static ColumnSpec text(std::string name, std::vector<std::string> choices = {}) {
    return {std::move(name), Kind::text, {}, std::move(choices)};
  }
};

// Inputs from users are exact (an extra column is a mistake); outputs of other
// tools promise "at least these columns" (DESIGN.md: curve.csv has at least
// h_m,F_N,a_m,phase), so their later columns may be ignored.
enum class TrailingColumns { rejected, ignored };

// Columns by name. Asking for a column that was not expected, or as the wrong
// kind, is a programming error (std::logic_error).
class CsvTable {
 public:
  std::size_t rows() const { return lines_.size(); }
  const std::vector<double>& real(std::string_view column) const;
  const std::vector<std::string>& text(std::string_view column) const;
  // "FILE:LINE" of data row `row`, for errors found later (e.g. a non-monotonic curve).
  std::string where(std::size_t row) const;
  const std::filesystem::path& source() const { return source_; }

 private:
  friend CsvTable parse_csv(std::string_view, std::string_view, const std::vector<ColumnSpec>&, TrailingColumns);
  std::size_t index_of(std::string_view column, ColumnSpec::Kind kind) const;

  std::filesystem::path source_;
  std::vector<ColumnSpec> columns_;
  std::vector<std::vector<double>> reals_;        // per column; empty for text columns
  std::vector<std::vector<std::string>> texts_;   // per column; empty for real columns
  std::vector<std::size_t> lines_;                // source line of each row
};

CsvTable read_csv(const std::filesystem::path& file, const std::vector<ColumnSpec>& expected,
                  TrailingColumns trailing = TrailingColumns::rejected);
// The same for text in memory; `name` stands for the file in messages.
CsvTable parse_csv(std::string_view text, std::string_view name, const std::vector<ColumnSpec>& expected,
                   TrailingColumns trailing = TrailingColumns::rejected);

// One field of a row: a number or a text.
class CsvCell {
 public:
  template <class T, std::enable_if_t<std::is_arithmetic_v<T>, int> = 0>
  CsvCell(T x) : number_(static_cast<double>(x)), is_number_(true) {}  // NOLINT: implicit on purpose
  CsvCell(std::string_view s) : text_(s) {}                            // NOLINT
  CsvCell(const char* s) : text_(s) {}                                 // NOLINT
  CsvCell(const std::string& s) : text_(s) {}                          // NOLINT

 private:
  friend class CsvWriter;
  double number_ = 0;
  std::string_view text_;
  bool is_number_ = false;
};

//   CsvWriter csv(out.path_of("curve.csv"), {"h_m", "F_N", "a_m", "phase"});
//   csv.row({h, F, a, "load"});  ...  csv.commit();
// Nothing appears at the target until commit(). Non-finite numbers are written
// as nan/inf rather than thrown on: a diverged run should still leave its curve
// for diagnosis (read_csv then rejects it with the line).
class CsvWriter {
 public:
  CsvWriter(std::filesystem::path target, std::vector<std::string> header);
  void comment(std::string_view text);  // "# text"; for units or provenance
  // A text cell must not contain ',', a line break or start with '#' (std::invalid_argument).
  void row(std::initializer_list<CsvCell> cells);
  void commit() { file_.commit(); }

 private:
  AtomicFile file_;
  std::size_t columns_;
};

}  // namespace greenbody::io
