// The gaps an audit of issue 6 found: the law a compact was made with is
// recorded and checked when a crush starts from it; a Weibull modulus that the
// fracture tests do not determine is not used unless asked for; compaction to
// a target punch pressure; a failed run leaves no result-looking file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/case_file.h"
#include "common/errors.h"
#include "common/hdf5.h"
#include "common/law_file.h"
#include "common/sha256.h"
#include "dem/stages/crush.h"
#include "dem/stages/die_compaction.h"
#include "dem/stages/fracture.h"
#include "dem/stages/stage_common.h"
#include "law_fixtures.h"
#include "stage_files.h"

namespace greenbody::dem {
namespace {

namespace fs = std::filesystem;
using testing::elastic_plastic_law;
using testing::R;

using testing::slurp;
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = testing::fresh_dir("provenance", name);
  fs::create_directories(dir);
  return dir;
}

// A tabulated law file sampled from the example preset, its loading force
// scaled by `stiffer` (another valid law), with a /fracture of modulus m and
// its SE/m as calibrate marks it.
io::LawFile law_file(double stiffer = 1.0, double m = 8.0, bool identifiable = true, double relative_se = 0.1) {
  io::LawFile file = testing::sampled_law_file(elastic_plastic_law(), R, 30);
  for (double& F : file.tables.loading_force) F *= stiffer;
  file.fracture = {fracture_criterion_name, m, 0.02, "N", 1e-4, 2.0};
  file.fracture.modulus_identifiable = identifiable;
  file.fracture.modulus_relative_standard_error = relative_se;
  return file;
}

config::Case compact_on(const fs::path& law, std::vector<std::string> more = {}) {
  more.insert(more.begin(), {"law.family=tabulated", "law.file=" + law.string()});
  return config::from_string(die_compaction_schema(), "", "compact", more);
}

config::Case crush_with(std::vector<std::string> more) {
  more.insert(more.begin(), "fracture.from_law_file=true");
  return config::from_string(crush_schema(), "", "crush", more);
}

// /fracture modulus_identifiable and SE/m round-trip; a file written before
// them (no attributes) reads as identifiable.
TEST(StagesFractureModulus, LawFileKeepsIdentifiabilityAndReadsOldFiles) {
  const fs::path dir = fresh_dir("attribute");
  io::write_law_file(dir / "new.h5", law_file(1.0, 39.4, false, 0.48));
  const io::FractureModel m = io::read_law_file(dir / "new.h5").fracture;
  EXPECT_FALSE(m.modulus_identifiable);
  EXPECT_EQ(m.modulus_relative_standard_error, 0.48);
  io::write_law_file(dir / "inf.h5", law_file(1.0, 5.0, false, INFINITY));  // n = 1: SE not estimable
  EXPECT_TRUE(std::isinf(io::read_law_file(dir / "inf.h5").fracture.modulus_relative_standard_error));

  // The /fracture of an older greenbody: only the six attributes it wrote.
  io::write_law_file(dir / "old.h5", law_file(1.0, 39.4, false, 0.48));
  {
    h5::File f = h5::File::open_read_write(dir / "old.h5");
    f.remove("fracture");
    {
      const h5::Group g = f.create_group("fracture");
      g.set_attribute("criterion", std::string(fracture_criterion_name));
      g.set_attribute("weibull_modulus", 39.4);
      g.set_attribute("scale", 0.02);
      g.set_attribute("scale_units", std::string("N"));
      g.set_attribute("reference_diameter_m", 1e-4);
      g.set_attribute("size_exponent", 2.0);
    }
    f.close();
  }
  const io::FractureModel old = io::read_law_file(dir / "old.h5").fracture;
  EXPECT_TRUE(old.modulus_identifiable);
  EXPECT_EQ(old.modulus_relative_standard_error, 0.0);
  EXPECT_EQ(old.weibull_modulus, 39.4);
  // An attribute of the wrong value is refused, naming it.
  {
    h5::File f = h5::File::open_read_write(dir / "old.h5");
    f.open_group("fracture").set_attribute("modulus_identifiable", 2);
    f.close();
  }
  try {
    io::read_law_file(dir / "old.h5");
    ADD_FAILURE() << "modulus_identifiable = 2 accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("modulus_identifiable"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// fracture.from_law_file: the scale always; the modulus if identifiable, else
// none (m = 0) unless weibull_modulus_from says "law_file" or "case".
TEST(StagesFractureModulus, UnidentifiableModulusIsNotUsedUnlessAskedFor) {
  const fs::path dir = fresh_dir("modulus");
  io::write_law_file(dir / "good.h5", law_file(1.0, 8.0, true, 0.1));
  io::write_law_file(dir / "few.h5", law_file(1.0, 39.4, false, 0.48));
  const FractureSettings good = fracture_settings(crush_with({}), compact_on(dir / "good.h5"));
  EXPECT_EQ(good.weibull_modulus, 8.0);
  EXPECT_EQ(good.force, 0.02);
  EXPECT_EQ(good.weibull_modulus_source, "law file");

  const FractureSettings refused = fracture_settings(crush_with({}), compact_on(dir / "few.h5"));
  EXPECT_EQ(refused.weibull_modulus, 0.0);
  EXPECT_EQ(refused.force, 0.02);  // the scale is used
  EXPECT_EQ(refused.reference_radius, 0.5e-4);
  EXPECT_EQ(refused.size_exponent, 2.0);
  EXPECT_EQ(refused.weibull_modulus_source.rfind("none", 0), 0u) << refused.weibull_modulus_source;
  EXPECT_NE(refused.weibull_modulus_source.find("0.48"), std::string::npos) << refused.weibull_modulus_source;

  const FractureSettings opted = fracture_settings(crush_with({"fracture.weibull_modulus_from=law_file"}),
                                                   compact_on(dir / "few.h5"));
  EXPECT_EQ(opted.weibull_modulus, 39.4);
  const FractureSettings own = fracture_settings(
      crush_with({"fracture.weibull_modulus_from=case", "fracture.weibull_modulus=6"}), compact_on(dir / "few.h5"));
  EXPECT_EQ(own.weibull_modulus, 6.0);
  EXPECT_EQ(own.force, 0.02);
  // "case" also overrides an identifiable modulus.
  EXPECT_EQ(fracture_settings(crush_with({"fracture.weibull_modulus_from=case", "fracture.weibull_modulus=6"}),
                              compact_on(dir / "good.h5"))
                .weibull_modulus,
            6.0);
  fs::remove_all(dir);
}

std::vector<std::string> tiny_compact_keys() {
  return {"fill.count=60", "die.radius_m=2.2e-4", "fill.settle_min_steps=300", "fill.settle_max_steps=3000",
          "compact.target_relative_density=0.45", "compact.hold_min_steps=300", "compact.hold_max_steps=1000",
          "unload.settle_min_steps=300", "unload.settle_max_steps=1000", "eject.settle_min_steps=300",
          "eject.settle_max_steps=1000", "eject.steps=300", "run.report_every=0", "run.record_every=50"};
}

// The compact records the sha256 of its law file (summary.json, state/*.ckpt);
// a crush from it refuses a law file whose bytes changed since, naming both
// files and hashes; the unchanged law (or the same bytes) passes.
TEST(StagesProvenance, CrushRefusesALawFileSwappedAfterTheCompaction) {
  const fs::path dir = fresh_dir("swap");
  const fs::path law = dir / "contact_law.h5";
  io::write_law_file(law, law_file());
  const std::string original_sha = io::sha256_of_file(law);
  const fs::path compact = dir / "compact";
  run_die_compaction(compact_on(law, tiny_compact_keys()), io::OutputDir(compact), "test", false);
  ASSERT_TRUE(fs::exists(compact / "state" / "eject.ckpt"));
  const std::string summary = slurp(compact / "summary.json");
  EXPECT_NE(summary.find("\"law_file_sha256\": \"" + original_sha + "\""), std::string::npos) << summary;
  EXPECT_NE(summary.find(law.string()), std::string::npos);
  const stages::CheckpointHeader h =
      stages::read_checkpoint(compact / "state" / "eject.ckpt", {}, nullptr, nullptr, nullptr);
  EXPECT_EQ(h.law.sha256, original_sha);
  EXPECT_EQ(h.law.path, law.string());

  // The unchanged law: the crush starts (stopped at its first step).
  RunControl first_step;
  first_step.stop_after_steps = 1;
  const config::Case crush = config::from_string(crush_schema(), "", "crush", {"run.report_every=0"});
  EXPECT_TRUE(run_crush(crush, compact, io::OutputDir(dir / "crush_same"), "test", false, first_step).stopped);

  // Another valid law under the same name: refused before any step.
  const fs::path kept = dir / "original.h5";
  fs::copy_file(law, kept);
  io::write_law_file(law, law_file(1.2));
  const std::string swapped_sha = io::sha256_of_file(law);
  ASSERT_NE(swapped_sha, original_sha);
  try {
    run_crush(crush, compact, io::OutputDir(dir / "crush_swapped"), "test", false, first_step);
    ADD_FAILURE() << "the crush accepted a swapped law file";
  } catch (const io::InputError& e) {
    const std::string message = e.what();
    for (const std::string& word : {(compact / "state" / "eject.ckpt").string(), law.string(), original_sha,
                                    swapped_sha, std::string("greenbody-dem compact")})
      EXPECT_NE(message.find(word), std::string::npos) << word << " not in: " << message;
  }
  EXPECT_FALSE(fs::exists(dir / "crush_swapped" / "crush_axial.csv"));
  EXPECT_FALSE(fs::exists(dir / "crush_swapped" / io::effective_case_file));  // nothing left that looks like a result

  // The same bytes back: accepted again.
  fs::copy_file(kept, law, fs::copy_options::overwrite_existing);
  EXPECT_TRUE(run_crush(crush, compact, io::OutputDir(dir / "crush_back"), "test", false, first_step).stopped);
  fs::remove_all(dir);
}

// compact to a target punch pressure: the punch stops at the first step with
// F/(pi R_die^2) >= target, so within one step's pressure increment of it
// (< 1 % at 0.2 m/s here), and summary.json says which target stopped it.
TEST(StagesCompact, StopsAtTheTargetPunchPressure) {
  const fs::path dir = fresh_dir("pressure");
  const double target = 5e6;  // Pa: below the pressure at D = 0.6 (> 1e6 Pa already at 0.5)
  const config::Case c = config::from_string(
      die_compaction_schema(), "", "pressure case",
      {"fill.count=200", "die.radius_m=3.2e-4", "fill.settle_max_steps=20000", "stages.run=[\"fill\", \"compact\"]",
       "compact.target_relative_density=0.65", "compact.target_pressure_Pa=" + std::to_string(target),
       "compact.hold_min_steps=0", "compact.hold_max_steps=0", "run.report_every=0"});
  const DieCompactionResult r = run_die_compaction(c, io::OutputDir(dir), "test", false);
  std::printf("[ pressure ] target %.6g Pa: stopped at %.6g Pa (%+.3f %%), D %.4f\n", target, r.compact_stop_pressure,
              100 * (r.compact_stop_pressure / target - 1), r.compact_density);
  EXPECT_TRUE(r.compact_stopped_by_pressure);
  EXPECT_GE(r.compact_stop_pressure, target);
  EXPECT_LT(r.compact_stop_pressure, 1.01 * target);
  EXPECT_LT(r.compact_density, 0.65);
  const std::string summary = slurp(dir / "summary.json");
  EXPECT_NE(summary.find("\"compact_stopped_by\": \"target_pressure\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"compact_punch_pressure_at_stop_Pa\""), std::string::npos);
  fs::remove_all(dir);
}

// A run that fails leaves no effective_case.toml or curve behind (and puts
// back those of an earlier run in the same --out); a time step given by --set
// is blamed on the --set argument.
TEST(StagesCompact, FailedRunLeavesNoResultAndNamesTheOriginOfTheTimeStep) {
  const fs::path dir = fresh_dir("failed");
  const auto bad = config::from_string(die_compaction_schema(), "", "case",
                                       {"fill.count=200", "die.radius_m=3.2e-4", "run.time_step_s=1e-3"});
  try {
    run_die_compaction(bad, io::OutputDir(dir / "fresh"), "greenbody-dem compact --set run.time_step_s=1e-3 --out x",
                       false);
    ADD_FAILURE() << "a time step of 1 ms accepted";
  } catch (const io::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("--set argument 'run.time_step_s=1e-3'"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(dir / "fresh" / io::effective_case_file));
  EXPECT_FALSE(fs::exists(dir / "fresh" / "compaction.csv"));
  // An earlier result in the same --out is put back as it was.
  fs::create_directories(dir / "earlier");
  std::ofstream(dir / "earlier" / io::effective_case_file) << "# earlier\n";
  EXPECT_THROW(run_die_compaction(bad, io::OutputDir(dir / "earlier"), "test", false), io::InputError);
  EXPECT_EQ(slurp(dir / "earlier" / io::effective_case_file), "# earlier\n");
  EXPECT_FALSE(fs::exists(dir / "earlier" / "compaction.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace greenbody::dem
