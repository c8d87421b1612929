// Strict CSV reading (every malformed table is an InputError naming FILE:LINE and
// the column) and full-precision, atomic CSV writing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/csv.h"
#include "common/errors.h"

namespace greenbody::io {
namespace {

namespace fs = std::filesystem;
using config::Range;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "missing: " << (part) << "\nin: " << (text)

const std::vector<ColumnSpec> granule_tests{ColumnSpec::text("test_id"),
                                            ColumnSpec::real("granule_diameter_m", Range::above(0)),
                                            ColumnSpec::real("approach_m", Range::at_least(0)),
                                            ColumnSpec::real("force_N")};
const std::vector<ColumnSpec> fe_curve{ColumnSpec::real("h_m"), ColumnSpec::real("F_N"), ColumnSpec::real("a_m"),
                                       ColumnSpec::text("phase", {"load", "unload", "reload", "tension"})};

std::string error_of(const fs::path& file, const std::vector<ColumnSpec>& columns) {
  try {
    read_csv(file, columns);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << file;
  return "";
}

TEST(Csv, ReadsAGoodTable) {
  // Comments, blank lines, CRLF, a byte-order mark and spaces around fields are all fine.
  const CsvTable t = parse_csv("\xEF\xBB\xBF# rig 3, 2024-05-01\r\ntest_id, granule_diameter_m,approach_m,force_N\r\n"
                               "a1,1e-4,0,0\r\n\r\n# unloading\r\na1, 1.0e-4 ,+2e-6,-0.5\r\n",
                               "tests.csv", granule_tests);
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.text("test_id"), (std::vector<std::string>{"a1", "a1"}));
  EXPECT_EQ(t.real("granule_diameter_m"), (std::vector<double>{1e-4, 1e-4}));
  EXPECT_EQ(t.real("approach_m"), (std::vector<double>{0, 2e-6}));
  EXPECT_EQ(t.real("force_N"), (std::vector<double>{0, -0.5}));
  EXPECT_EQ(t.where(1), "tests.csv:6");
  EXPECT_EQ(t.source(), "tests.csv");
  EXPECT_THROW(t.real("test_id"), std::logic_error);   // a text column
  EXPECT_THROW(t.real("time_s"), std::logic_error);    // not a column
}

// Every file of the corpus and what its error must say.
const std::map<std::string, std::vector<std::string>> bad_cases{
    {"bad_header.csv",
     {":1: column 'approach': expected 'approach_m' as column 3. The header must be: test_id,granule_diameter_m,approach_m,force_N."}},
    {"missing_column.csv", {":1: column 'force_N': missing. The header must be:"}},
    {"extra_column.csv", {":1: column 'time_s': not expected (extra column)."}},
    {"short_row.csv", {":4: 3 fields, expected 4. Each row needs: test_id,granule_diameter_m,approach_m,force_N."}},
    {"non_numeric.csv", {":4: column 'force_N': 'abc' is not a number. Write a decimal number such as 0.0012 or 1.2e-3."}},
    {"crlf_non_numeric.csv", {":4: column 'force_N': '0.01x' is not a number."}},
    {"nan.csv", {":3: column 'approach_m': nan is not allowed. Give a finite number or remove the row."}},
    {"inf.csv", {":3: column 'force_N': inf is not allowed."}},
    {"negative_diameter.csv",
     {":3: column 'granule_diameter_m': -1e-04 is out of range. Use a value with granule_diameter_m > 0."}},
    {"empty.csv", {":1: empty file (no header). The first line must be the header: test_id,granule_diameter_m,approach_m,force_N."}},
    {"comments_only.csv", {":1: empty file (no header)."}},
    {"header_only.csv", {":1: no data rows after the header. Add at least one row."}},
    {"empty_field.csv", {":2: column 'force_N': empty value. Give a number in every field."}},
    {"bad_phase.csv", {":3: column 'phase': 'loading' is not one of the choices. Use one of: load, unload, reload, tension."}},
    {"several_errors.csv",
     {":2: 5 fields, expected 4.", ":3: column 'granule_diameter_m': 'x' is not a number.", ":4: column 'approach_m': '-' is not a number."}},
};

TEST(Csv, BadCasesNameFileLineAndColumn) {
  const fs::path dir = fs::path(GREENBODY_SOURCE_DIR) / "tests/data/bad_cases";
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    ++files;
    const std::string name = entry.path().filename().string();
    const auto expected = bad_cases.find(name);
    ASSERT_NE(expected, bad_cases.end()) << name << " is in the corpus but not in this test";
    const std::string message = error_of(entry.path(), name == "bad_phase.csv" ? fe_curve : granule_tests);
    for (const auto& part : expected->second) EXPECT_HAS(message, entry.path().string() + part);
  }
  EXPECT_EQ(files, bad_cases.size());
}

TEST(Csv, ManyErrorsAreCapped) {
  std::string text = "h_m,F_N,a_m,phase\n";
  for (int i = 0; i < 30; ++i) text += "0,x,0,load\n";
  try {
    parse_csv(text, "curve.csv", fe_curve);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_HAS(m, "curve.csv:2: column 'F_N': 'x' is not a number.");
    EXPECT_HAS(m, "curve.csv:21: column 'F_N'");
    EXPECT_EQ(m.find("curve.csv:22: column"), std::string::npos);
    EXPECT_HAS(m, "\ncurve.csv: ... and 10 more problems.");
  }
}

TEST(Csv, MissingFileIsAnInputError) {
  EXPECT_HAS(error_of("/nonexistent/tests.csv", granule_tests),
             "/nonexistent/tests.csv: cannot open the CSV file: No such file or directory. Check the path.");
  EXPECT_HAS(error_of(fs::temp_directory_path(), granule_tests), "is a directory");
}

class CsvWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("greenbody-test-csv-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CsvWriterTest, RoundTripsEveryDoubleExactly) {
  const std::vector<double> values{0.1, 1.0 / 3.0, 1e-300, -0.0, 123456789.123456789, 5e-324,
                                   std::numeric_limits<double>::max(), 2.0 / 3.0 * 1e-6};
  const fs::path file = dir_ / "curve.csv";
  {
    CsvWriter csv(file, {"h_m", "F_N", "a_m", "phase"});
    csv.comment("units: SI; written by the test");
    for (const double v : values) csv.row({v, -v, 2, "load"});
    csv.row({std::size_t{7}, 7L, 7.0f, std::string("tension")});
    EXPECT_FALSE(fs::exists(file)) << "visible before commit()";
    csv.commit();
  }
  const CsvTable t = read_csv(file, fe_curve);
  ASSERT_EQ(t.rows(), values.size() + 1);
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(t.real("h_m")[i], values[i]);
    EXPECT_EQ(std::signbit(t.real("h_m")[i]), std::signbit(values[i]));
    EXPECT_EQ(t.real("F_N")[i], -values[i]);
  }
  EXPECT_EQ(t.real("a_m").back(), 7.0);
  EXPECT_EQ(t.text("phase").back(), "tension");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1) << "temporary file left";
}

TEST_F(CsvWriterTest, RejectsWhatCouldNotBeReadBack) {
  CsvWriter csv(dir_ / "x.csv", {"a", "b"});
  EXPECT_THROW(csv.row({1.0}), std::invalid_argument);
  EXPECT_THROW(csv.row({1.0, "x,y"}), std::invalid_argument);
  EXPECT_THROW(csv.row({1.0, "#x"}), std::invalid_argument);
  EXPECT_THROW(csv.row({1.0, "x\ny"}), std::invalid_argument);
  EXPECT_THROW(csv.row({1.0, ""}), std::invalid_argument);
  EXPECT_THROW(csv.comment("two\nlines"), std::invalid_argument);
}

TEST_F(CsvWriterTest, UncommittedWriterLeavesNothing) {
  { CsvWriter csv(dir_ / "curve.csv", {"h_m"}); csv.row({1.0}); }
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(CsvWriterTest, NonFiniteIsWrittenAndThenRejectedOnReading) {
  const fs::path file = dir_ / "curve.csv";
  CsvWriter csv(file, {"h_m", "F_N", "a_m", "phase"});
  csv.row({0.0, std::nan(""), 0.0, "load"});
  csv.commit();
  EXPECT_HAS(error_of(file, fe_curve), file.string() + ":2: column 'F_N': nan is not allowed.");
}

}  // namespace
}  // namespace greenbody::io

TEST(Csv, TrailingColumnsOfAnotherToolsOutputMayBeIgnored) {
  using greenbody::io::ColumnSpec;
  using greenbody::io::TrailingColumns;
  const std::string text = "h_m,F_N,plastic_dissipation_J\n0,0,0\n1e-6,2e-3,1e-9\n";
  const std::vector<ColumnSpec> columns = {ColumnSpec::real("h_m"), ColumnSpec::real("F_N")};
  EXPECT_THROW(greenbody::io::parse_csv(text, "curve.csv", columns), greenbody::io::InputError);
  const auto table = greenbody::io::parse_csv(text, "curve.csv", columns, TrailingColumns::ignored);
  ASSERT_EQ(table.rows(), 2u);
  EXPECT_EQ(table.real("F_N")[1], 2e-3);
  // Rows must still have as many fields as the header.
  try {
    greenbody::io::parse_csv("h_m,F_N,extra\n0,0\n", "curve.csv", columns, TrailingColumns::ignored);
    FAIL() << "short row accepted";
  } catch (const greenbody::io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("curve.csv:2: 2 fields, expected 3"), std::string::npos) << e.what();
  }
}
