// contact_law.h5 schema 1: exact round trip, atomic writes, and one test per
// way the reader must reject a file (each bad file is a good one edited through
// the raw HDF5 layer, so the writer's own checks cannot hide the reader's).
#include "common/law_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "common/errors.h"
#include "common/hdf5.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;
using namespace greenbody;
using io::LawFile;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// A law with every field set to something that is not a default.
LawFile full_law() {
  LawFile law;
  law.provenance = {"0.1.0", "0123456789ab", "2024-05-01T12:00:00Z", std::string(64, 'a'),
                    std::string(64, 'b'), "greenbody-calibrate law case.toml --set fit.branches=all"};
  law.parameters.names = {"yield_stress_Pa", "hardening_exponent", "bond_strength_Pa"};
  law.parameters.units = {"Pa", "1", "Pa"};
  law.parameters.values = {2.5e7, 0.31, 1.1e6};
  law.parameters.standard_errors = {1.25e5, 0.0125, inf};  // the bond is not identifiable
  law.parameters.covariance = {1.5625e10, -3.1, 0, -3.1, 1.5625e-4, 0, 0, 0, 0};

  io::LawTables& t = law.tables;
  t.reference_stress_Pa = 2.5e7;
  t.reference_radius_m = 5e-5;
  t.youngs_modulus_Pa = 3.1e9;
  t.poisson_ratio = 0.3;
  t.interpolation = "loglog-linear";
  for (int i = 0; i < 5; ++i) {
    const double x = std::pow(10.0, -4.0 + 0.8 * i);  // h/R_ref from 1e-4 to 0.16
    t.h_over_R.push_back(x);
    t.loading_force.push_back(2.0 * std::pow(x, 1.5) + 0.1 * i);
    t.loading_contact_radius.push_back(std::sqrt(x));
    t.residual_approach.push_back(0.4 * x * i / 4.0);
    t.unloading_force_exponent.push_back(1.5 - 0.05 * i);
    t.unloading_radius_exponent.push_back(0.5 + 0.01 * i);
    t.pull_off_force.push_back(0.01 * x);
    t.bond_energy_J_per_m2.push_back(0.2 + i);
    t.tangential_bond_force.push_back(0.005 * x);
  }

  io::FeRun run;
  run.radius_m = 5e-5;
  run.h_max_over_R = 0.1;
  run.case_sha256 = std::string(64, 'c');
  run.h_m = {0, 1e-6, 5e-6, 3e-6, -1e-7};
  run.F_N = {0, 0.01, 0.2, 0.05, -0.001};
  run.a_m = {0, 2e-6, 9e-6, 9e-6, 1e-6};
  run.phase = {0, 0, 0, 1, 3};
  law.fe_runs["hmax_0.100"] = run;
  run.h_max_over_R = 0.3;
  run.phase = {0, 1, 2, 1, 3};
  law.fe_runs["hmax_0.300"] = run;

  law.fit.runs = {"hmax_0.100", "hmax_0.300"};
  law.fit.branches = {"loading", "unloading", "tension"};
  law.fit.rms = {0.01, 0.02, 0.03, 0.04, 0.05, 0.06};
  law.fit.tolerance = {0.05, 0.05, 0.1};

  law.fracture = {"max_contact_force", 4.2, 0.35, "N", 1e-4, -0.75};
  return law;
}

// Doubles compared bit for bit: a round trip may not even flip a last bit.
std::vector<std::uint64_t> bits(const std::vector<double>& values) {
  std::vector<std::uint64_t> out(values.size());
  if (!values.empty()) std::memcpy(out.data(), values.data(), values.size() * sizeof(double));
  return out;
}
std::uint64_t bits(double value) { return bits(std::vector<double>{value}).front(); }

void expect_identical(const LawFile& a, const LawFile& b) {
  EXPECT_EQ(a.schema_version, b.schema_version);
  EXPECT_EQ(a.law_family, b.law_family);
  EXPECT_EQ(a.units, b.units);
  const auto& pa = a.provenance;
  const auto& pb = b.provenance;
  EXPECT_EQ(pa.tool_version, pb.tool_version);
  EXPECT_EQ(pa.git_revision, pb.git_revision);
  EXPECT_EQ(pa.created_utc, pb.created_utc);
  EXPECT_EQ(pa.source_data_sha256, pb.source_data_sha256);
  EXPECT_EQ(pa.case_sha256, pb.case_sha256);
  EXPECT_EQ(pa.command, pb.command);

  EXPECT_EQ(a.parameters.names, b.parameters.names);
  EXPECT_EQ(a.parameters.units, b.parameters.units);
  EXPECT_EQ(bits(a.parameters.values), bits(b.parameters.values));
  EXPECT_EQ(bits(a.parameters.standard_errors), bits(b.parameters.standard_errors));
  EXPECT_EQ(bits(a.parameters.covariance), bits(b.parameters.covariance));

  const auto& ta = a.tables;
  const auto& tb = b.tables;
  EXPECT_EQ(bits(ta.reference_stress_Pa), bits(tb.reference_stress_Pa));
  EXPECT_EQ(bits(ta.reference_radius_m), bits(tb.reference_radius_m));
  EXPECT_EQ(bits(ta.youngs_modulus_Pa), bits(tb.youngs_modulus_Pa));
  EXPECT_EQ(bits(ta.poisson_ratio), bits(tb.poisson_ratio));
  EXPECT_EQ(ta.interpolation, tb.interpolation);
  for (auto column : {&io::LawTables::h_over_R, &io::LawTables::loading_force,
                      &io::LawTables::loading_contact_radius, &io::LawTables::residual_approach,
                      &io::LawTables::unloading_force_exponent, &io::LawTables::unloading_radius_exponent,
                      &io::LawTables::pull_off_force, &io::LawTables::bond_energy_J_per_m2,
                      &io::LawTables::tangential_bond_force})
    EXPECT_EQ(bits(ta.*column), bits(tb.*column));

  ASSERT_EQ(a.fe_runs.size(), b.fe_runs.size());
  for (auto ia = a.fe_runs.begin(), ib = b.fe_runs.begin(); ia != a.fe_runs.end(); ++ia, ++ib) {
    EXPECT_EQ(ia->first, ib->first);
    EXPECT_EQ(bits(ia->second.radius_m), bits(ib->second.radius_m));
    EXPECT_EQ(bits(ia->second.h_max_over_R), bits(ib->second.h_max_over_R));
    EXPECT_EQ(ia->second.case_sha256, ib->second.case_sha256);
    EXPECT_EQ(bits(ia->second.h_m), bits(ib->second.h_m));
    EXPECT_EQ(bits(ia->second.F_N), bits(ib->second.F_N));
    EXPECT_EQ(bits(ia->second.a_m), bits(ib->second.a_m));
    EXPECT_EQ(ia->second.phase, ib->second.phase);
  }

  EXPECT_EQ(a.fit.runs, b.fit.runs);
  EXPECT_EQ(a.fit.branches, b.fit.branches);
  EXPECT_EQ(bits(a.fit.rms), bits(b.fit.rms));
  EXPECT_EQ(bits(a.fit.tolerance), bits(b.fit.tolerance));

  EXPECT_EQ(a.fracture.criterion, b.fracture.criterion);
  EXPECT_EQ(bits(a.fracture.weibull_modulus), bits(b.fracture.weibull_modulus));
  EXPECT_EQ(bits(a.fracture.scale), bits(b.fracture.scale));
  EXPECT_EQ(a.fracture.scale_units, b.fracture.scale_units);
  EXPECT_EQ(bits(a.fracture.reference_diameter_m), bits(b.fracture.reference_diameter_m));
  EXPECT_EQ(bits(a.fracture.size_exponent), bits(b.fracture.size_exponent));
}

std::vector<std::string> directory_listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  return names;
}

class LawFileTest : public greenbody::testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    file_ = dir_ / "contact_law.h5";
  }

  // Writes a good file, then changes it through the raw layer.
  void write_then_edit(const std::function<void(const h5::File&)>& edit, const LawFile& law = full_law()) {
    io::write_law_file(file_, law);
    h5::File f = h5::File::open_read_write(file_);
    edit(f);
  }

  // read_law_file must throw InputError whose message holds every word.
  void expect_rejected(const std::vector<std::string>& words) {
    try {
      io::read_law_file(file_);
      ADD_FAILURE() << "read_law_file accepted the file";
    } catch (const io::InputError& e) {
      const std::string message = e.what();
      for (const std::string& word : words)
        EXPECT_NE(message.find(word), std::string::npos) << "'" << word << "' not in: " << message;
      EXPECT_NE(message.find(file_.string()), std::string::npos) << message;
      EXPECT_NE(message.find("greenbody-calibrate law"), std::string::npos) << message;
    }
  }

  fs::path file_;
};

// Replaces dataset `name` of `group` by `data` with shape `dims`.
template <class T>
void replace(const h5::Group& group, const std::string& name, const std::vector<T>& data,
             std::vector<hsize_t> dims = {}) {
  group.remove(name);
  group.create_dataset(name, data, std::move(dims));
}

// ---------------------------------------------------------------- round trips and writing

TEST_F(LawFileTest, FullLawRoundTripsBitForBit) {
  const LawFile law = full_law();
  io::write_law_file(file_, law);
  expect_identical(io::read_law_file(file_), law);
  EXPECT_EQ(directory_listing(dir_), std::vector<std::string>{"contact_law.h5"});  // no temporary left
}

TEST_F(LawFileTest, EmptyFeRunsAndFitRoundTrip) {
  LawFile law = full_law();
  law.fe_runs.clear();
  law.fit = {};
  law.fracture = {};  // no fracture criterion
  io::write_law_file(file_, law);
  {
    const h5::File f = h5::File::open_read(file_);
    EXPECT_TRUE(f.open_group("fe_runs").children().empty());
    EXPECT_TRUE(f.open_group("fit").children().empty());
  }
  expect_identical(io::read_law_file(file_), law);
}

TEST_F(LawFileTest, PresetFamilyNeedsNoTables) {
  LawFile law = full_law();
  law.law_family = "hertz_mindlin";
  law.tables = {};
  io::write_law_file(file_, law);
  {
    const h5::File f = h5::File::open_read(file_);
    EXPECT_TRUE(f.open_group("tables").children().empty());
  }
  expect_identical(io::read_law_file(file_), law);
}

TEST_F(LawFileTest, WriteReplacesAnExistingFile) {
  io::write_law_file(file_, full_law());
  LawFile law = full_law();
  law.provenance.tool_version = "0.2.0";
  io::write_law_file(file_, law);
  EXPECT_EQ(io::read_law_file(file_).provenance.tool_version, "0.2.0");
}

TEST_F(LawFileTest, WriteIntoMissingDirectoryFailsAndLeavesNothing) {
  const fs::path target = dir_ / "missing" / "contact_law.h5";
  try {
    io::write_law_file(target, full_law());
    ADD_FAILURE() << "no OutputError";
  } catch (const io::OutputError& e) {
    EXPECT_EQ(std::string(e.what()), target.string() + ": cannot write: " + (dir_ / "missing").string() +
                                         " is not an existing directory");
  }
  EXPECT_TRUE(directory_listing(dir_).empty());
}

TEST_F(LawFileTest, WriteUnderARegularFileFailsAndLeavesNothing) {
  std::ofstream(dir_ / "plain.txt") << "x\n";
  EXPECT_THROW(io::write_law_file(dir_ / "plain.txt" / "contact_law.h5", full_law()), io::OutputError);
  EXPECT_EQ(directory_listing(dir_), std::vector<std::string>{"plain.txt"});
}

TEST_F(LawFileTest, FailedRenameRemovesTheTemporaryFile) {
  fs::create_directories(file_ / "occupied");  // a non-empty directory cannot be replaced
  try {
    io::write_law_file(file_, full_law());
    ADD_FAILURE() << "no OutputError";
  } catch (const io::OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot move the finished file into place"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(directory_listing(dir_), std::vector<std::string>{"contact_law.h5"});
  EXPECT_TRUE(fs::is_directory(file_));
}

TEST_F(LawFileTest, InvalidLawIsNotWritten) {
  LawFile law = full_law();
  law.tables.loading_force[1] = nan;
  try {
    io::write_law_file(file_, law);
    ADD_FAILURE() << "no OutputError";
  } catch (const io::OutputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/tables/loading_force: NaN at index 1"), std::string::npos) << message;
    EXPECT_NE(message.find("not written"), std::string::npos) << message;
  }
  EXPECT_TRUE(directory_listing(dir_).empty());
}

// The file explains itself to someone who has only h5dump.
TEST_F(LawFileTest, H5dumpHeaderShowsUnitsAndSchemaVersion) {
  // hdf5-tools is a dependency (scripts/install-deps.sh): its absence is a failure, not a skip.
  ASSERT_EQ(std::system("command -v h5dump > /dev/null 2>&1"), 0) << "h5dump not on PATH: run scripts/install-deps.sh";
  io::write_law_file(file_, full_law());
  const std::string command = "h5dump -H '" + file_.string() + "'";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string header;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) header.append(buffer, n);
  ASSERT_EQ(pclose(pipe), 0) << header;
  EXPECT_NE(header.find("ATTRIBUTE \"schema_version\""), std::string::npos) << header;
  EXPECT_NE(header.find("ATTRIBUTE \"units\""), std::string::npos) << header;
  EXPECT_NE(header.find("ATTRIBUTE \"description\""), std::string::npos) << header;
  EXPECT_NE(header.find("DATASET \"loading_force\""), std::string::npos) << header;
}

// ---------------------------------------------------------------- what the reader rejects

TEST_F(LawFileTest, RejectsAMissingFile) { expect_rejected({"no such file"}); }

TEST_F(LawFileTest, RejectsAFileThatIsNotHdf5) {
  std::ofstream(file_) << "h_over_R,loading_force\n";
  expect_rejected({"not an HDF5 file"});
}

TEST_F(LawFileTest, RejectsAMissingGroup) {
  write_then_edit([](const h5::File& f) { f.remove("fracture"); });
  expect_rejected({"/fracture: missing group"});
}

TEST_F(LawFileTest, RejectsAMissingDataset) {
  write_then_edit([](const h5::File& f) { f.open_group("tables").remove("loading_force"); });
  expect_rejected({"/tables/loading_force: missing dataset"});
}

TEST_F(LawFileTest, RejectsAnotherSchemaVersion) {
  write_then_edit([](const h5::File& f) { f.set_attribute("schema_version", 2); });
  expect_rejected({"schema_version is 2", "supports schema_version 1"});
}

TEST_F(LawFileTest, RejectsASchemaVersionOfTheWrongType) {
  write_then_edit([](const h5::File& f) { f.set_attribute("schema_version", std::string("1")); });
  expect_rejected({"attribute schema_version: holds strings, expected integers"});
}

TEST_F(LawFileTest, RejectsAnUnknownLawFamily) {
  write_then_edit([](const h5::File& f) { f.set_attribute("law_family", std::string("jkr")); });
  expect_rejected({"law_family is 'jkr'", "tabulated"});
}

TEST_F(LawFileTest, RejectsATabulatedLawWithoutTables) {
  write_then_edit([](const h5::File& f) {
    f.remove("tables");
    f.create_group("tables");
  });
  expect_rejected({"/tables: attribute reference_stress_Pa: missing"});
}

TEST_F(LawFileTest, RejectsAPresetLawWithoutTablesGroup) {
  LawFile law = full_law();
  law.law_family = "elastic_plastic_adhesive";
  law.tables = {};
  write_then_edit([](const h5::File& f) { f.remove("tables"); }, law);
  expect_rejected({"/tables: missing group"});
}

TEST_F(LawFileTest, RejectsACovarianceThatIsNotSquare) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("parameters"), "covariance", std::vector<double>(6, 0.0), {3, 2});
  });
  expect_rejected({"/parameters/covariance: shape is [3 x 2], expected [3 x 3]"});
}

TEST_F(LawFileTest, RejectsParameterArraysOfDifferentLengths) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("parameters"), "standard_errors", std::vector<double>{1.0, 2.0});
  });
  expect_rejected({"/parameters/standard_errors: shape is [2], expected [3]", "/parameters/names"});
}

TEST_F(LawFileTest, RejectsATableColumnShorterThanTheGrid) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("tables"), "pull_off_force", std::vector<double>(4, 0.0));
  });
  expect_rejected({"/tables/pull_off_force: shape is [4], expected [5]", "/tables/h_over_R"});
}

TEST_F(LawFileTest, RejectsFeRunColumnsOfDifferentLengths) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("fe_runs").open_group("hmax_0.300"), "a_m", std::vector<double>(7, 0.0));
  });
  expect_rejected({"/fe_runs/hmax_0.300/a_m: shape is [7], expected [5]"});
}

TEST_F(LawFileTest, RejectsFitRmsThatIsNotRunsByBranches) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("fit"), "rms", std::vector<double>(6, 0.01), {3, 2});  // transposed
  });
  expect_rejected({"/fit/rms: shape is [3 x 2], expected [2 x 3]", "runs x branches"});
}

TEST_F(LawFileTest, RejectsNaNInATable) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("tables"), "loading_contact_radius", std::vector<double>{0.01, 0.02, nan, 0.1, 0.4});
  });
  expect_rejected({"/tables/loading_contact_radius: NaN at index 2"});
}

TEST_F(LawFileTest, RejectsInfInAnFeRun) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("fe_runs").open_group("hmax_0.100"), "F_N", std::vector<double>{0, 1, -inf, 1, 0});
  });
  expect_rejected({"/fe_runs/hmax_0.100/F_N: -inf at index 2, expected finite"});
}

TEST_F(LawFileTest, RejectsNaNInTheFitRmsNamingRowAndColumn) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("fit"), "rms", std::vector<double>{0.01, 0.02, 0.03, 0.04, 0.05, nan}, {2, 3});
  });
  expect_rejected({"/fit/rms: NaN at [1][2]"});
}

TEST_F(LawFileTest, RejectsNaNStandardErrorsButNotInfinity) {
  // full_law() has +inf already (a parameter that is not identifiable) and reads fine.
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("parameters"), "standard_errors", std::vector<double>{1, nan, inf});
  });
  expect_rejected({"/parameters/standard_errors: NaN at index 1"});
}

TEST_F(LawFileTest, RejectsNaNInANumericAttribute) {
  write_then_edit([](const h5::File& f) { f.open_group("tables").set_attribute("reference_stress_Pa", nan); });
  expect_rejected({"/tables: attribute reference_stress_Pa is NaN, expected finite and > 0"});
}

TEST_F(LawFileTest, RejectsAGridThatIsNotStrictlyAscending) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("tables"), "h_over_R", std::vector<double>{1e-4, 1e-3, 1e-3, 1e-2, 0.1});
  });
  expect_rejected({"/tables/h_over_R: not strictly ascending: 0.001 at index 2 follows 0.001"});
}

TEST_F(LawFileTest, RejectsAGridThatIsNotPositive) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("tables"), "h_over_R", std::vector<double>{0, 1e-3, 1e-2, 0.05, 0.1});
  });
  expect_rejected({"/tables/h_over_R: 0 at index 0, expected finite and > 0"});
}

TEST_F(LawFileTest, RejectsNegativeTableForces) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("tables"), "loading_force", std::vector<double>{0, 0.1, -0.2, 0.3, 0.4});
  });
  expect_rejected({"/tables/loading_force: -0.2 at index 2, expected finite and >= 0"});
}

TEST_F(LawFileTest, RejectsResidualApproachBeyondHmax) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("tables"), "residual_approach", std::vector<double>{0, 0, 0.5, 0, 0});
  });
  expect_rejected({"/tables/residual_approach: 0.5 at index 2, expected below its h_max/R_ref"});
}

TEST_F(LawFileTest, RejectsNegativeContactRadiusInAnFeRun) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("fe_runs").open_group("hmax_0.100"), "a_m", std::vector<double>{0, -1e-6, 0, 0, 0});
  });
  expect_rejected({"/fe_runs/hmax_0.100/a_m: -1e-06 at index 1, expected finite and >= 0"});
}

TEST_F(LawFileTest, RejectsUnknownPhases) {
  write_then_edit([](const h5::File& f) {
    replace(f.open_group("fe_runs").open_group("hmax_0.300"), "phase", std::vector<int>{0, 1, 7, 1, 3});
  });
  expect_rejected({"/fe_runs/hmax_0.300/phase: unknown phase 7 at index 2", "3 = tension"});
}

TEST_F(LawFileTest, RejectsAnActiveFractureCriterionWithoutScale) {
  write_then_edit([](const h5::File& f) { f.open_group("fracture").set_attribute("scale", 0.0); });
  expect_rejected({"/fracture: attribute scale is 0, expected finite and > 0"});
}

}  // namespace
