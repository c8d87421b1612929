// The granule fracture threshold end to end (issues 5 and 6): `greenbody-calibrate
// law --fractures` on the bundled Powder A fracture tests, with real
// greenbody-fem plate runs (one per granule diameter, calibrate/fracture_fit.h,
// the code `material --fractures` runs too) and pair runs on the coarse mesh, writes a /fracture that
// the DEM's crush takes (fracture.from_law_file), in the DEM's criterion and
// units, with a scale that matches what the data were made from.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "calibrate/cli/law_command.h"
#include "calibrate/fracture_fit.h"
#include "calibrate/law/granule_strength.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/law_file.h"
#include "dem/stages/crush.h"
#include "dem/stages/die_compaction.h"
#include "dem/stages/fracture.h"
#include "scratch_dir.h"

namespace greenbody::calibrate {
namespace {

const std::string data_dir = std::string(GREENBODY_SOURCE_DIR) + "/examples/powder_A/granule_tests/";

// The noise-free FE loading force of the data at approach h (granule_tests/README.md).
double noise_free_force(const std::string& file, double h) {
  using io::ColumnSpec;
  const auto t = io::read_csv(file, {ColumnSpec::real("h_m"), ColumnSpec::real("F_N"),
                                     ColumnSpec::real("contact_radius_m"), ColumnSpec::text("phase")});
  const auto &x = t.real("h_m"), &F = t.real("F_N");
  for (std::size_t i = 1; i < t.rows(); ++i)
    if (t.text("phase")[i] == "load" && x[i] >= h) return F[i - 1] + (F[i] - F[i - 1]) * (h - x[i - 1]) / (x[i] - x[i - 1]);
  return NAN;
}

class FractureThreshold : public greenbody::testing::ScratchDirTest {};

TEST_F(FractureThreshold, BundledFractureTestsGiveTheDemAThresholdInItsCriterion) {
  const std::filesystem::path fem = std::filesystem::path(GREENBODY_BINARY_DIR) / "bin" / "greenbody-fem";
  ASSERT_TRUE(std::filesystem::exists(fem)) << fem << ": build greenbody-fem (this test runs it)";
  // The data's true material (README) stands in for material.toml: the
  // identification lands within ~1 % of it (calibrate/README.md).
  std::ofstream(dir_ / "material.toml") << "[material]\nmodel = \"j2\"\nyoungs_modulus_Pa = 1e9\npoisson_ratio = 0.3\n"
                                           "yield_stress_Pa = 5e6\nhardening = \"linear\"\nhardening_modulus_Pa = 50e6\n";
  // One shallow pair run (the law is not under test here), the plate run of
  // the fractures at the data's plate friction 0.3. The data have no size
  // effect (force at h = 0.12 D ~ D^2, times a Weibull factor): k = 2.
  const config::Case c = config::from_string(
      law_schema(), "", "law case",
      {"inputs.material=\"" + (dir_ / "material.toml").string() + "\"",
       "inputs.fractures=\"" + data_dir + "fractures.csv\"", "fem.executable=\"" + fem.string() + "\"",
       "fem.refinement=\"coarse\"", "runs.count=1", "runs.h_max_over_R_min=0.05", "runs.h_max_over_R_max=0.05",
       "runs.load_steps=8", "fracture.volume_scaling=false", "fracture.plate_friction=0.3", "fracture.load_steps=30"});
  ASSERT_EQ(run_law(c, io::OutputDir(dir_ / "out"), "test", ""), 0);
  const auto law_path = dir_ / "out" / "contact_law.h5";
  const io::LawFile law = io::read_law_file(law_path);
  const io::FractureModel& m = law.fracture;
  EXPECT_EQ(m.criterion, dem::fracture_criterion_name);
  EXPECT_EQ(m.scale_units, "N");
  EXPECT_DOUBLE_EQ(m.reference_diameter_m, 100e-6);
  EXPECT_DOUBLE_EQ(m.size_exponent, 2.0);

  // The DEM crush takes it.
  const config::Case compact = config::from_string(dem::die_compaction_schema(), "", "compact",
                                                   {"law.family=tabulated", "law.file=" + law_path.string()});
  const config::Case crush = config::from_string(dem::crush_schema(), "", "crush", {"fracture.from_law_file=true"});
  const dem::FractureSettings f = dem::fracture_settings(crush, compact);
  EXPECT_EQ(f.force, m.scale);
  EXPECT_DOUBLE_EQ(f.reference_radius, 50e-6);
  // Three tests do not determine m (SE/m ~ 0.78/sqrt(3) > 0.3): marked, and
  // the DEM takes the scale but not m unless asked (fracture.weibull_modulus_from).
  EXPECT_FALSE(m.modulus_identifiable);
  EXPECT_GT(m.modulus_relative_standard_error, 0.3);
  EXPECT_EQ(f.weibull_modulus, 0.0);
  const config::Case opt_in = config::from_string(
      dem::crush_schema(), "", "crush", {"fracture.from_law_file=true", "fracture.weibull_modulus_from=law_file"});
  EXPECT_EQ(dem::fracture_settings(opt_in, compact).weibull_modulus, m.weibull_modulus);

  // The parameters with standard errors.
  const auto& p = law.parameters;
  const auto index = [&](const char* name) {
    return static_cast<std::size_t>(std::find(p.names.begin(), p.names.end(), name) - p.names.begin());
  };
  ASSERT_LT(index("weibull_modulus"), p.names.size());
  ASSERT_LT(index("weibull_scale_N"), p.names.size());
  const double m_se = p.standard_errors[index("weibull_modulus")], F0_se = p.standard_errors[index("weibull_scale_N")];
  EXPECT_DOUBLE_EQ(p.values[index("weibull_scale_N")], m.scale);

  // What the data were made from: the median fracture force of a 100 um
  // granule is the noise-free loading force at h = 0.12 D, so its Weibull
  // scale (63 % quantile) is F_med / ln2^(1/8) in plate force. The criterion
  // is F_eq,FE = r F with r = F_eq,FE / F_FE of the FE plate state; r from
  // the per-test values of fracture_criterion.csv (h/D 0.115-0.127: r changes
  // by < 1 % over that range).
  const double F_med = noise_free_force(data_dir + "A2_noise_free.csv", 0.12 * 100e-6);
  using io::ColumnSpec;
  std::vector<ColumnSpec> columns = {ColumnSpec::text("test_id")};
  for (const char* k : {"granule_diameter_m", "fracture_approach_m", "fracture_force_N", "fe_force_N",
                        "equivalent_force_N", "sigma1_max_Pa", "sigma1_r_m", "sigma1_z_m", "love_weber_mean_Pa",
                        "equivalent_force_at_reference_N"})
    columns.push_back(ColumnSpec::real(k));
  const auto rows = io::read_csv(dir_ / "out" / "fracture_criterion.csv", columns);
  ASSERT_EQ(rows.rows(), 3u);
  double ln_r = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const double r = rows.real("equivalent_force_N")[i] / rows.real("fe_force_N")[i];
    std::printf("%s: F = %.5g N, F_FE = %.5g N, F_eq,FE = %.5g N (r = %.4f), sigma1_max = %.4g Pa, "
                "sigma1_max / |sigma_mean| = %.3f\n",
                rows.text("test_id")[i].c_str(), rows.real("fracture_force_N")[i], rows.real("fe_force_N")[i],
                rows.real("equivalent_force_N")[i], r, rows.real("sigma1_max_Pa")[i],
                rows.real("sigma1_max_Pa")[i] / std::abs(rows.real("love_weber_mean_Pa")[i]));
    // The coarse FE force at the measured approach agrees with the measured
    // force (noise-free data; coarse mesh and the FE code differ by ~1-2 %).
    EXPECT_NEAR(rows.real("fe_force_N")[i] / rows.real("fracture_force_N")[i], 1.0, 0.03);
    ln_r += std::log(r) / 3;
    // Brought to D_ref by the fitted size law (the Weibull plot's abscissa).
    EXPECT_NEAR(rows.real("equivalent_force_at_reference_N")[i],
                rows.real("equivalent_force_N")[i] * std::pow(100e-6 / rows.real("granule_diameter_m")[i], 2.0),
                1e-12 * rows.real("equivalent_force_N")[i]);
  }
  const double expected = std::exp(ln_r) * F_med / std::pow(std::log(2.0), 1.0 / 8);
  std::printf("m = %.4g +- %.3g, F_0 = %.5g +- %.2g N; expected F_0 = r F_med / ln2^(1/8) = %.5g N (r = %.4f, "
              "F_med = %.5g N): %+.2f %%\n",
              m.weibull_modulus, m_se, m.scale, F0_se, expected, std::exp(ln_r), F_med, 100 * (m.scale / expected - 1));
  // Three tests: the sample's own scatter sets the errors (SE of ln F_0 ~
  // 1.05/(m sqrt 3)); "a few %" is the bound.
  EXPECT_NEAR(m.scale / expected, 1.0, 0.03);
  EXPECT_NEAR(m.weibull_modulus, 8.0, 2 * m_se);
  EXPECT_NEAR(m.modulus_relative_standard_error, m_se / m.weibull_modulus, 1e-12);

  // The same file with /fracture in the old criterion (mean equatorial stress
  // F/(pi R^2), in Pa) is refused, naming the criterion it has and the one needed.
  io::LawFile old = law;
  old.fracture = {"equatorial_mean_axial_stress", 8.0, 4e6, "Pa", 1e-4, -0.375};
  const auto old_path = dir_ / "old_criterion.h5";
  io::write_law_file(old_path, old);
  const config::Case old_compact = config::from_string(dem::die_compaction_schema(), "", "compact",
                                                       {"law.family=tabulated", "law.file=" + old_path.string()});
  try {
    dem::fracture_settings(crush, old_compact);
    FAIL() << "accepted criterion " << old.fracture.criterion;
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dem::fracture_criterion_name), std::string::npos) << what;
    EXPECT_NE(what.find("equatorial_mean_axial_stress"), std::string::npos) << what;
  }
}

// SE(m)/m above 0.3 marks the modulus not identifiable in /fracture (and an
// infinite SE, one test or all equal, too); the rest of /fracture is the fit's.
TEST(FractureModel, MarksTheWeibullModulusIdentifiableOnlyBelowThirtyPercentError) {
  greenbody::calibrate::FractureThreshold f;
  f.reference_diameter = 1e-4;
  f.weibull.fit.modulus = 10;
  f.weibull.fit.scale = 0.03;
  f.weibull.fit.volume_scaling = false;
  for (const auto& [se, identifiable] : {std::pair{2.9, true}, std::pair{3.1, false}, std::pair{double(INFINITY), false}}) {
    f.weibull.fit.modulus_se = se;
    const io::FractureModel m = fracture_model(f);
    EXPECT_EQ(m.modulus_identifiable, identifiable) << "SE " << se;
    EXPECT_EQ(m.modulus_relative_standard_error, se / 10) << "SE " << se;
    EXPECT_EQ(m.weibull_modulus, 10);
    EXPECT_EQ(m.scale, 0.03);
    EXPECT_EQ(m.size_exponent, 2.0);
    EXPECT_EQ(m.criterion, dem::fracture_criterion_name);
  }
  const std::string toml = fracture_toml(f, "test");
  EXPECT_NE(toml.find("modulus_identifiable = false"), std::string::npos) << toml;
}

}  // namespace
}  // namespace greenbody::calibrate
