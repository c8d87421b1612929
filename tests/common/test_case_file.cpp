// The strict case-file layer: every user mistake must come back as an InputError
// that names file, line, column and key and says how to fix it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/case_file.h"
#include "common/errors.h"

namespace greenbody::config {
namespace {

// A schema shaped like the fem case (DESIGN.md), plus a nested table and lists.
Schema test_schema() {
  Schema s("greenbody-test");
  s.table("geometry", "The granule and its mesh")
      .real("radius_m", 50e-6, "m", "granule radius R", Range::above(0))
      .string("mesh", "quarter_disk", "mesh name in meshes/")
      .integer("refinement", 3, "global mesh refinement level", Range::between(0, 8))
      .table("material", "Constitutive law of the granule")
      .string("model", "j2", "constitutive model", {"j2", "deshpande_fleck"})
      .real("youngs_modulus_Pa", 200e9, "Pa", "Young's modulus E", Range::above(0))
      .real("poisson_ratio", 0.3, "", "Poisson's ratio", {-1, 0.5, true, true})
      .table("loading", "Displacement-controlled load program")
      .real("h_max_over_R", 0.3, "", "largest approach over radius, h_max/R", {0, 0.5, true, false})
      .integer("load_steps", 50, "steps to h_max", Range::at_least(1))
      .boolean("unload", true, "unload after h_max")
      .real_list("checkpoints_over_R", {0.1, 0.2}, "", "h/R at which fields are written", Range::above(0))
      .table("stage.fill", "Filling the die")
      .string_list("walls", {"die"}, "walls present", {"die", "punch", "platen"})
      .real("target_density", 0.35, "", "relative density of the loose fill", Range::between(0, 1));
  return s;
}

// The message of the InputError that `read` throws; a test failure (naming
// `what`) and "" when it throws none.
template <class Read>
std::string input_error_of(const Read& read, const std::string& what) {
  try {
    read();
  } catch (const io::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << what;
  return "";
}

// The message of the InputError that parsing `toml` (as file "case.toml") throws.
std::string error_of(const std::string& toml, const std::vector<std::string>& overrides = {}) {
  return input_error_of([&] { from_string(test_schema(), toml, "case.toml", overrides); }, toml);
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "missing: " << (part) << "\nin: " << (text)

TEST(CaseFile, DefaultsAndEmptyFile) {
  for (const Case& c : {defaults(test_schema()), from_string(test_schema(), "", "empty.toml")}) {
    EXPECT_EQ(c.real("geometry.radius_m"), 50e-6);
    EXPECT_EQ(c.integer("geometry.refinement"), 3);
    EXPECT_EQ(c.string("material.model"), "j2");
    EXPECT_TRUE(c.boolean("loading.unload"));
    EXPECT_EQ(c.real_list("loading.checkpoints_over_R"), (std::vector<double>{0.1, 0.2}));
    EXPECT_EQ(c.string_list("stage.fill.walls"), (std::vector<std::string>{"die"}));
    EXPECT_FALSE(c.was_set("geometry.radius_m"));
  }
  EXPECT_EQ(from_string(test_schema(), "", "empty.toml").source(), "empty.toml");
}

TEST(CaseFile, ValuesFromFile) {
  const Case c = from_string(test_schema(), R"(
[geometry]
radius_m = 1    # an integer where a real is expected is fine
refinement = 5
[material]
model = "deshpande_fleck"
[loading]
unload = false
checkpoints_over_R = [0.05, 1]
[stage.fill]
walls = ["die", "punch"]
)", "case.toml");
  EXPECT_EQ(c.real("geometry.radius_m"), 1.0);
  EXPECT_EQ(c.integer("geometry.refinement"), 5);
  EXPECT_EQ(c.string("material.model"), "deshpande_fleck");
  EXPECT_FALSE(c.boolean("loading.unload"));
  EXPECT_EQ(c.real_list("loading.checkpoints_over_R"), (std::vector<double>{0.05, 1.0}));
  EXPECT_EQ(c.string_list("stage.fill.walls"), (std::vector<std::string>{"die", "punch"}));
  EXPECT_TRUE(c.was_set("geometry.radius_m"));
  EXPECT_FALSE(c.was_set("geometry.mesh"));
  EXPECT_EQ(c.real("loading.h_max_over_R"), 0.3);  // untouched default
}

TEST(CaseFile, InlineAndDottedTablesAreTheSameTables) {
  const Case c = from_string(test_schema(), "geometry = { refinement = 1 }\nstage.fill.target_density = 0.4\n", "case.toml");
  EXPECT_EQ(c.integer("geometry.refinement"), 1);
  EXPECT_EQ(c.real("stage.fill.target_density"), 0.4);
}

TEST(CaseFile, UnknownKeySuggestsClosestAndListsKeys) {
  const std::string m = error_of("[geometry]\nradius_m = 1e-4\nradus_m = 2e-4\n");
  EXPECT_HAS(m, "case.toml:3:1: key 'geometry.radus_m': unknown key.");
  EXPECT_HAS(m, "Did you mean 'radius_m'?");
  EXPECT_HAS(m, "The keys of [geometry] are: radius_m, mesh, refinement.");
}

TEST(CaseFile, KeyInTheWrongTableSaysWhereItBelongs) {
  const std::string m = error_of("[material]\nrefinement = 2\n");
  EXPECT_HAS(m, "case.toml:2:1: key 'material.refinement': unknown key.");
  EXPECT_HAS(m, "It belongs in [geometry].");
  EXPECT_HAS(error_of("radius_m = 1e-4\n"), "case.toml:1:1: key 'radius_m': not inside a known table. It belongs in [geometry].");
}

TEST(CaseFile, UnknownTable) {
  const std::string m = error_of("[geometry]\nrefinement = 2\n\n[geomtry]\nradius_m = 1\n");
  EXPECT_HAS(m, "case.toml:4:2: table 'geomtry': unknown table.");
  EXPECT_HAS(m, "Did you mean 'geometry'?");
  EXPECT_HAS(m, "The tables are: [geometry], [material], [loading], [stage.fill].");
  EXPECT_HAS(error_of("[stage.fil]\n"), "table 'stage.fil': unknown table. Did you mean 'stage.fill'?");
  EXPECT_HAS(error_of("[stage]\nwalls = []\n"), "case.toml:2:1: key 'stage.walls': not inside a known table.");
}

TEST(CaseFile, TableWrittenAsValue) {
  EXPECT_HAS(error_of("geometry = 3\n"),
             "case.toml:1:12: table 'geometry': expected a table, found an integer (3). Write it as a [geometry] section.");
}

TEST(CaseFile, WrongTypeSaysExpectedAndFound) {
  const std::string m = error_of("[geometry]\nrefinement = 2.5\nradius_m = \"big\"\n[loading]\nunload = \"yes\"\n");
  EXPECT_HAS(m, "case.toml:2:14: key 'geometry.refinement': expected an integer, found a real number (2.5). Write e.g. refinement = 3.");
  EXPECT_HAS(m, "case.toml:3:12: key 'geometry.radius_m': expected a real number, found a string (\"big\"). Write e.g. radius_m = 5e-05.");
  EXPECT_HAS(m, "case.toml:5:10: key 'loading.unload': expected a boolean (true or false), found a string (\"yes\").");
  EXPECT_HAS(error_of("[material]\nmodel = 2\n"), "key 'material.model': expected a string, found an integer (2)");
  EXPECT_HAS(error_of("[loading]\nload_steps = 10.0\n"), "expected an integer, found a real number (10.0)");
  EXPECT_HAS(error_of("[loading]\ncheckpoints_over_R = 0.1\n"),
             "key 'loading.checkpoints_over_R': expected an array of real numbers, found a real number (0.1). "
             "Write e.g. checkpoints_over_R = [0.1, 0.2].");
}

TEST(CaseFile, OutOfRangeGivesTheRange) {
  EXPECT_HAS(error_of("[loading]\nh_max_over_R = 0.7\n"),
             "case.toml:2:16: key 'loading.h_max_over_R': 0.7 is out of range. Use a value with 0 < h_max_over_R <= 0.5.");
  EXPECT_HAS(error_of("[loading]\nh_max_over_R = 0\n"), "0 is out of range");
  EXPECT_HAS(error_of("[geometry]\nrefinement = 9\n"), "Use a value with 0 <= refinement <= 8.");
  EXPECT_HAS(error_of("[loading]\nload_steps = 0\n"), "Use a value with load_steps >= 1.");
  EXPECT_HAS(error_of("[geometry]\nradius_m = -1e-5\n"), "-1e-05 is out of range. Use a value with radius_m > 0.");
}

TEST(CaseFile, NanAndInfinityAreRejected) {
  EXPECT_HAS(error_of("[geometry]\nradius_m = nan\n"), "case.toml:2:12: key 'geometry.radius_m': nan is not allowed. Give a finite number.");
  EXPECT_HAS(error_of("[geometry]\nradius_m = inf\n"), "inf is not allowed");
  EXPECT_HAS(error_of("[material]\npoisson_ratio = -inf\n"), "-inf is not allowed");
}

TEST(CaseFile, BadChoiceListsTheChoices) {
  EXPECT_HAS(error_of("[material]\nmodel = \"j3\"\n"),
             "case.toml:2:9: key 'material.model': \"j3\" is not one of the choices. Did you mean \"j2\"? "
             "Use one of: \"j2\", \"deshpande_fleck\".");
  EXPECT_HAS(error_of("[stage.fill]\nwalls = [\"die\", \"plate\"]\n"),
             "case.toml:2:17: key 'stage.fill.walls[1]': \"plate\" is not one of the choices. Did you mean \"platen\"?");
}

TEST(CaseFile, ListElementsAreCheckedOneByOne) {
  const std::string m = error_of("[loading]\ncheckpoints_over_R = [0.1, -0.2, \"x\"]\n");
  EXPECT_HAS(m, "case.toml:2:28: key 'loading.checkpoints_over_R[1]': -0.2 is out of range.");
  EXPECT_HAS(m, "case.toml:2:34: key 'loading.checkpoints_over_R[2]': expected a real number, found a string (\"x\").");
}

TEST(CaseFile, SyntaxErrorHasLineAndColumn) {
  const std::string m = error_of("[geometry]\nradius_m = \n");
  EXPECT_HAS(m, "case.toml:2:");
  EXPECT_HAS(m, ": TOML syntax error: ");
  EXPECT_HAS(m, "Fix the syntax at this position");
  EXPECT_HAS(error_of("[geometry\n"), "case.toml:1:");
}

TEST(CaseFile, DuplicateKeyIsReported) {
  const std::string m = error_of("[geometry]\nrefinement = 1\nrefinement = 2\n");
  EXPECT_HAS(m, "case.toml:3:");
  EXPECT_HAS(m, "TOML syntax error");
  EXPECT_HAS(m, "refinement");
  EXPECT_HAS(error_of("[loading]\n[loading]\n"), "case.toml:2:");
}

TEST(CaseFile, AllErrorsAreReportedTogetherInFileOrder) {
  // toml++ keeps tables sorted by name; the report follows the file.
  const std::string m = error_of(
      "[material]\n"
      "model = \"elastic\"\n"    // line 2: bad choice
      "[geometry]\n"
      "refinement = \"fine\"\n"  // line 4: wrong type
      "radus_m = 1\n"             // line 5: unknown key
      "[loading]\n"
      "h_max_over_R = 0.9\n"      // line 7: out of range
      "[geomtry]\n",              // line 8: unknown table
      {"loading.load_steps=0"});
  const std::vector<std::string> expected_starts{
      "case.toml:2:9: key 'material.model'",       "case.toml:4:14: key 'geometry.refinement'",
      "case.toml:5:1: key 'geometry.radus_m'",     "case.toml:7:16: key 'loading.h_max_over_R'",
      "case.toml:8:2: table 'geomtry'",            "--set loading.load_steps=0: key 'loading.load_steps'"};
  std::vector<std::string> lines;
  for (std::size_t start = 0; start < m.size();) {
    const std::size_t end = std::min(m.find('\n', start), m.size());
    lines.push_back(m.substr(start, end - start));
    start = end + 1;
  }
  ASSERT_EQ(lines.size(), expected_starts.size()) << m;
  for (std::size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(lines[i].rfind(expected_starts[i], 0), 0u) << lines[i];
}

TEST(CaseFile, OverridesWinOverTheFile) {
  const Case c = from_string(test_schema(), "[loading]\nh_max_over_R = 0.2\n", "case.toml",
                             {"loading.h_max_over_R=0.4", "material.model=deshpande_fleck", "geometry.mesh=\"fine.msh\"",
                              " loading.checkpoints_over_R = [0.3] ", "loading.unload=false", "geometry.refinement=4",
                              "geometry.refinement=6"});
  EXPECT_EQ(c.real("loading.h_max_over_R"), 0.4);
  EXPECT_EQ(c.string("material.model"), "deshpande_fleck");  // bare word
  EXPECT_EQ(c.string("geometry.mesh"), "fine.msh");          // TOML string
  EXPECT_EQ(c.real_list("loading.checkpoints_over_R"), std::vector<double>{0.3});
  EXPECT_FALSE(c.boolean("loading.unload"));
  EXPECT_EQ(c.integer("geometry.refinement"), 6);  // the last --set wins
  EXPECT_TRUE(c.was_set("material.model"));
}

TEST(CaseFile, BadOverridesNameTheSetOption) {
  EXPECT_HAS(error_of("", {"loading.h_max_over_R"}),
             "--set loading.h_max_over_R: override: missing '='. Write --set table.key=value, e.g. --set geometry.radius_m=5e-05.");
  EXPECT_HAS(error_of("", {"loading.h_max_ovr_R=0.3"}),
             "--set loading.h_max_ovr_R=0.3: key 'loading.h_max_ovr_R': unknown key. Did you mean 'loading.h_max_over_R'? "
             "--print-defaults lists every key.");
  EXPECT_HAS(error_of("", {"loading.h_max_over_R=abc"}),
             "--set loading.h_max_over_R=abc: key 'loading.h_max_over_R': 'abc' is not a valid value. "
             "Give a real number, e.g. --set loading.h_max_over_R=0.3.");
  EXPECT_HAS(error_of("", {"loading.h_max_over_R=0.9"}),
             "--set loading.h_max_over_R=0.9: key 'loading.h_max_over_R': 0.9 is out of range. Use a value with 0 < h_max_over_R <= 0.5.");
  EXPECT_HAS(error_of("", {"loading.load_steps=2.5"}), "--set loading.load_steps=2.5: key 'loading.load_steps': expected an integer");
  EXPECT_HAS(error_of("", {"material.model=j3"}), "--set material.model=j3: key 'material.model': \"j3\" is not one of the choices.");
  EXPECT_HAS(error_of("", {"loading.load_steps=1\nx = 2"}), "is not a valid value");
}

TEST(CaseFile, FileAndOverrideErrorsComeTogether) {
  const std::string m = error_of("[geometry]\nrefinement = -1\n", {"loading.unload=maybe"});
  EXPECT_HAS(m, "case.toml:2:14: key 'geometry.refinement'");
  EXPECT_HAS(m, "\n--set loading.unload=maybe: key 'loading.unload': 'maybe' is not a valid value.");
}

TEST(CaseFile, DocumentedDefaultsAreCommentedAndLoadBack) {
  const Schema schema = test_schema();
  const std::string text = documented_defaults(schema);
  EXPECT_HAS(text, "# greenbody-test case file.");
  EXPECT_HAS(text, "# The granule and its mesh\n[geometry]\n# m — granule radius R [radius_m > 0]\nradius_m = 5e-05\n");
  EXPECT_HAS(text, "# constitutive model [one of: \"j2\", \"deshpande_fleck\"]\nmodel = \"j2\"\n");
  EXPECT_HAS(text, "# Pa — Young's modulus E [youngs_modulus_Pa > 0]\nyoungs_modulus_Pa = 2e+11\n");
  EXPECT_HAS(text, "[loading]\n# largest approach over radius, h_max/R [0 < h_max_over_R <= 0.5]\nh_max_over_R = 0.3\n");
  EXPECT_HAS(text, "checkpoints_over_R = [0.1, 0.2]\n");
  EXPECT_HAS(text, "[stage.fill]\n");

  const Case back = from_string(schema, text, "defaults.toml");
  EXPECT_EQ(back.to_toml(), text);
  EXPECT_EQ(back.sha256(), defaults(schema).sha256());
}

TEST(CaseFile, EffectiveCaseRoundTripsExactly) {
  const Schema schema = test_schema();
  const Case c = from_string(schema,
                             "[geometry]\nradius_m = 0.1\nmesh = \"a \\\"b\\\" \\\\ c\\td\"\nrefinement = 0\n"
                             "[material]\nyoungs_modulus_Pa = 1\npoisson_ratio = -0.3333333333333333\n"
                             "[loading]\ncheckpoints_over_R = []\n",
                             "case.toml", {"stage.fill.walls=[]", "loading.h_max_over_R=0.1234567890123456789"});
  const Case back = from_string(schema, c.to_toml(), "effective.toml");
  EXPECT_EQ(back.string("geometry.mesh"), "a \"b\" \\ c\td");
  EXPECT_EQ(back.real("material.youngs_modulus_Pa"), 1.0);
  EXPECT_EQ(back.real("material.poisson_ratio"), -1.0 / 3.0);
  EXPECT_EQ(back.real("loading.h_max_over_R"), c.real("loading.h_max_over_R"));  // bit-exact
  EXPECT_TRUE(back.real_list("loading.checkpoints_over_R").empty());
  EXPECT_TRUE(back.string_list("stage.fill.walls").empty());
  EXPECT_EQ(back.to_toml(), c.to_toml());
  EXPECT_EQ(back.sha256(), c.sha256());
  EXPECT_NE(c.sha256(), defaults(schema).sha256());
  EXPECT_EQ(c.sha256().size(), 64u);
}

TEST(CaseFile, LoadReadsAFileAndNamesIt) {
  const auto dir = std::filesystem::temp_directory_path() / ("greenbody-test-case-file-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "case.toml";
  std::ofstream(file) << "[geometry]\nrefinement = 1\nfoo = 2\n";
  EXPECT_HAS(input_error_of([&] { load(test_schema(), file); }, file.string()),
             file.string() + ":3:1: key 'geometry.foo': unknown key.");
  std::ofstream(file) << "[geometry]\nrefinement = 1\n";
  const Case c = load(test_schema(), file, {"geometry.refinement=2"});
  EXPECT_EQ(c.integer("geometry.refinement"), 2);
  EXPECT_EQ(c.source(), file);

  EXPECT_HAS(input_error_of([&] { load(test_schema(), dir / "missing.toml"); }, "missing.toml"),
             (dir / "missing.toml").string() + ": cannot open the case file: No such file or directory.");
  EXPECT_THROW(load(test_schema(), dir), io::InputError);
  std::filesystem::remove_all(dir);
}

// A case's paths are read from its file's folder; absolute ones, empty ones
// and those of a case without a file are kept as given.
TEST(CaseFile, PathsAreRelativeToTheCaseFilesFolder) {
  EXPECT_EQ(resolve_relative_to("runs/a/case.toml", "law.h5"), std::filesystem::path("runs/a/law.h5"));
  EXPECT_EQ(resolve_relative_to("/srv/case.toml", "../data/tests.csv"), std::filesystem::path("/srv/../data/tests.csv"));
  EXPECT_EQ(resolve_relative_to("case.toml", "law.h5"), std::filesystem::path("law.h5"));  // case in the working dir
  EXPECT_EQ(resolve_relative_to("runs/case.toml", "/abs/law.h5"), std::filesystem::path("/abs/law.h5"));
  EXPECT_EQ(resolve_relative_to("", "law.h5"), std::filesystem::path("law.h5"));  // defaults and --set only
  EXPECT_TRUE(resolve_relative_to("runs/case.toml", "").empty());                 // "" = no file, not the folder
  const Case c = from_string(test_schema(), "", "cases/empty.toml");
  EXPECT_EQ(resolve_relative_to(c.source(), "mesh.msh"), std::filesystem::path("cases/mesh.msh"));
}

TEST(CaseFile, ProgrammingErrorsAreLogicErrors) {
  const Case c = defaults(test_schema());
  EXPECT_THROW(c.real("geometry.refinement"), std::logic_error);  // an integer key
  EXPECT_THROW(c.real("geometry.nothing"), std::logic_error);
  EXPECT_THROW(c.was_set("nothing.here"), std::logic_error);

  EXPECT_THROW(Schema("t").real("x", 1, "m", "key before any table"), std::logic_error);
  EXPECT_THROW(Schema("t").table("a", "").real("x", -1, "m", "bad default", Range::above(0)), std::logic_error);
  EXPECT_THROW(Schema("t").table("a", "").string("m", "x", "bad default", {"y"}), std::logic_error);
  EXPECT_THROW(Schema("t").table("a", "").integer("n", 1, "").integer("n", 2, ""), std::logic_error);
  EXPECT_THROW(Schema("t").table("a", "").table("a", ""), std::logic_error);
  EXPECT_THROW(Schema("t").table("a", "").integer("b", 1, "").table("a.b", ""), std::logic_error);
  EXPECT_THROW(Schema("t").table("a b", ""), std::logic_error);
}

TEST(CaseFile, RangeDescriptions) {
  EXPECT_EQ(Range::above(0).describe("E"), "E > 0");
  EXPECT_EQ(Range::at_least(1).describe("n"), "n >= 1");
  EXPECT_EQ(Range::between(0, 0.5).describe("x"), "0 <= x <= 0.5");
  EXPECT_EQ((Range{-1, 0.5, true, true}.describe("nu")), "-1 < nu < 0.5");
  EXPECT_TRUE(Range{}.unbounded());
  EXPECT_FALSE(Range::above(0).contains(0));
  EXPECT_TRUE(Range::at_least(0).contains(0));
}

}  // namespace
}  // namespace greenbody::config
