// pipeline/pass_through: a sub-tool's schema read back from its documented
// defaults (what --print-defaults prints) keeps every table, key, kind and
// default; the pipeline file's prefixed tables are checked strictly (file,
// line, key); the generated sub-case holds exactly the keys that were set and
// loads into the tool's real schema with the same values.
#include "pipeline/pass_through.h"

#include <gtest/gtest.h>

#include "common/errors.h"

namespace greenbody::pipeline {
namespace {

config::Schema tool_schema() {
  config::Schema s("greenbody-tool");
  s.table("powder", "The granules")
      .real("radius_m", 50e-6, "m", "granule radius", config::Range::above(0))
      .real("friction", 0.58, "", "mu")
      .string("size_distribution", "monodisperse", "radii", {"monodisperse", "log_normal"});
  s.table("fill", "Packing")
      .integer("count", 300, "N", config::Range::at_least(0))
      .boolean("settle", true, "settle under gravity");
  s.table("stage.crush", "nested")
      .real_list("fractions", {0.5, 0.25}, "", "stop fractions")
      .string_list("run", {"fill", "compact"}, "stages");
  return s;
}

config::Schema prefixed() {
  config::Schema s("greenbody run");
  s.table("pipeline", "own").string("name", "x", "name");
  add_prefixed_tables(s, "dem", config::documented_defaults(tool_schema()), "greenbody-tool");
  return s;
}

TEST(PassThrough, SchemaFromDocumentedDefaultsKeepsEveryKey) {
  const auto tool = tool_schema();
  const auto s = prefixed();
  for (const auto& table : tool.tables()) {
    const auto* t = s.find_table("dem." + table.name);
    ASSERT_NE(t, nullptr) << table.name;
    ASSERT_EQ(t->keys.size(), table.keys.size()) << table.name;
    for (std::size_t i = 0; i < table.keys.size(); ++i) {
      EXPECT_EQ(t->keys[i].name, table.keys[i].name);  // the tool's order, not toml++'s
      EXPECT_EQ(t->keys[i].kind, table.keys[i].kind) << table.keys[i].name;
      EXPECT_EQ(t->keys[i].default_value, table.keys[i].default_value) << table.keys[i].name;
    }
  }
  // The tool's documentation travels along (for the pipeline's --print-defaults).
  EXPECT_NE(s.find_key("dem.powder.radius_m")->doc.find("granule radius"), std::string::npos);
}

TEST(PassThrough, SubCaseHasTheSetKeysAndLoadsIntoTheToolSchema) {
  const auto s = prefixed();
  const auto c = config::from_string(s,
                                     "[pipeline]\nname = \"A\"\n[dem.powder]\nradius_m = 4e-5\nsize_distribution = "
                                     "\"log_normal\"\n[dem.fill]\ncount = 2000\n[dem.stage.crush]\nrun = [\"fill\"]\n",
                                     "pipe.toml", {"dem.powder.friction=2", "dem.stage.crush.fractions=[0.1, 1]"});
  const std::string text = sub_case_toml(c, "dem");
  EXPECT_EQ(text.find("settle"), std::string::npos) << text;  // not set: the tool's default applies
  EXPECT_EQ(text.find("name"), std::string::npos) << text;    // not under the prefix
  const auto sub = config::from_string(tool_schema(), text, "generated.toml");
  EXPECT_EQ(sub.real("powder.radius_m"), 4e-5);
  EXPECT_EQ(sub.real("powder.friction"), 2.0);  // an integer-looking real stays a real ("2.0")
  EXPECT_EQ(sub.string("powder.size_distribution"), "log_normal");
  EXPECT_EQ(sub.integer("fill.count"), 2000);
  EXPECT_TRUE(sub.boolean("fill.settle"));
  EXPECT_EQ(sub.real_list("stage.crush.fractions"), (std::vector<double>{0.1, 1.0}));
  EXPECT_EQ(sub.string_list("stage.crush.run"), (std::vector<std::string>{"fill"}));
  EXPECT_TRUE(sub.was_set("powder.radius_m"));
  EXPECT_FALSE(sub.was_set("fill.settle"));
}

TEST(PassThrough, UnknownKeyAndWrongTypeNameFileLineAndKey) {
  const auto s = prefixed();
  try {
    config::from_string(s, "[dem.fill]\ncont = 3\n", "pipe.toml");
    FAIL();
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("pipe.toml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("dem.fill.cont"), std::string::npos) << m;
    EXPECT_NE(m.find("count"), std::string::npos) << m;  // the suggestion
  }
  try {
    config::from_string(s, "[dem.powder]\nradius_m = \"big\"\n", "pipe.toml");
    FAIL();
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("pipe.toml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("dem.powder.radius_m"), std::string::npos) << m;
  }
  EXPECT_THROW(config::from_string(s, "[dem.nothing]\nx = 1\n", "pipe.toml"), io::InputError);
}

TEST(PassThrough, RealsAreAlwaysTomlReals) {
  EXPECT_EQ(toml_real(2.0), "2.0");
  EXPECT_EQ(toml_real(0.5), "0.5");
  EXPECT_EQ(std::stod(toml_real(1e-300)), 1e-300);
  EXPECT_NE(toml_real(1e22).find_first_of(".e"), std::string::npos);
}

TEST(PassThrough, UnparsableDefaultsAreAnInputError) {
  config::Schema s("x");
  EXPECT_THROW(add_prefixed_tables(s, "dem", "[a\nb = ", "greenbody-tool"), io::InputError);
}

}  // namespace
}  // namespace greenbody::pipeline
