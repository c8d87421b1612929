// The FE runner: parallel child processes, results cached by the hash of their
// inputs, a failed run reported with its log; the material fit through it.
#include <gtest/gtest.h>

#include "analytic_plate_model.h"
#include "calibrate/fem_runner.h"
#include "calibrate/material/material_fit.h"
#include "common/errors.h"
#include "scratch_dir.h"

namespace greenbody::calibrate {
namespace {

class FemRunnerTest : public greenbody::testing::ScratchDirTest {
 protected:
  FemRunnerOptions options() const {
    FemRunnerOptions o;
    o.executable = std::string(GREENBODY_SOURCE_DIR) + "/tests/calibrate/fake_fem.py";
    o.cache = dir_ / "cache";
    o.jobs = 2;
    return o;
  }
};

PlateRun run_at(double yield_stress) { return {{1e9, 0.3, yield_stress, 5e7}, 100e-6, 15e-6}; }

TEST_F(FemRunnerTest, RunsInParallelCachesAndReusesFinishedRuns) {
  FemRunner runner(options());
  FemPlateModel model(runner);
  const std::vector<PlateRun> batch = {run_at(4e6), run_at(5e6), run_at(6e6), run_at(5e6)};
  const auto curves = model.run(batch);
  ASSERT_EQ(curves.size(), 4u);
  EXPECT_EQ(runner.processes_started(), 3);  // the repeated test shares its run
  // The curve is the surrogate's (what the fake solver computes).
  const PlateCurve expected = testing::AnalyticPlateModel::curve(batch[1]);
  EXPECT_NEAR(curves[1].loading_force(10e-6) / expected.loading_force(10e-6), 1.0, 1e-9);
  EXPECT_NEAR(curves[1].unloading_force(14e-6) / expected.unloading_force(14e-6), 1.0, 1e-6);
  // A second calibration (or a resumed one) reuses every finished run.
  FemRunner again(options());
  FemPlateModel model2(again);
  model2.run(batch);
  EXPECT_EQ(again.processes_started(), 0);
  EXPECT_EQ(again.cache_hits(), 3);
}

TEST_F(FemRunnerTest, GranulesOfOtherSizesShareOneScaledRun) {
  FemRunner runner(options());
  FemPlateModel model(runner);
  PlateRun small = run_at(5e6), large = run_at(5e6);
  small.diameter = 90e-6;
  small.h_max = 0.15 * small.diameter;
  large.diameter = 112e-6;
  large.h_max = 0.15 * large.diameter * (1 + 2e-4);  // within the similarity tolerance
  PlateRun other = large;
  other.h_max = 0.16 * large.diameter;  // not: its own run
  const auto curves = model.run({small, large, other});
  EXPECT_EQ(runner.processes_started(), 2);
  // F scales as D^2 at equal h/D: the scaled run equals the size's own curve.
  for (const auto& [curve, run] : {std::pair{curves[0], small}, std::pair{curves[1], large}}) {
    const PlateCurve own = testing::AnalyticPlateModel::curve(run);
    const double h = 0.1 * run.diameter;
    EXPECT_NEAR(curve.loading_force(h) / own.loading_force(h), 1.0, 1e-6);
  }
}

TEST_F(FemRunnerTest, AFailedRunIsReportedWithItsLog) {
  FemRunner runner(options());
  FemPlateModel model(runner);
  try {
    model.run({run_at(5e6), run_at(-1.0)});
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("exit code 1"), std::string::npos) << m;
    EXPECT_NE(m.find("Newton did not converge"), std::string::npos) << m;
  }
}

TEST_F(FemRunnerTest, MaterialFitThroughChildProcesses) {
  // The fit machinery end to end with processes: the fake solver's own curves
  // as data, so the fit must return the truth from a perturbed start.
  std::vector<PlateTest> tests;
  for (const double d : {90e-6, 112e-6}) {
    PlateTest t;
    t.id = "T" + std::to_string(static_cast<int>(d * 1e6));
    t.diameter = d;
    const PlateCurve c = testing::AnalyticPlateModel::curve({{1e9, 0.3, 5e6, 5e7}, d, 0.15 * d});
    for (int i = 1; i <= 40; ++i) t.approach.push_back(0.15 * d * i / 40), t.force.push_back(c.loading_force(0.15 * d * i / 40));
    t.peak = t.approach.size() - 1;
    for (int i = 1; i <= 10; ++i) {
      const double h = c.unload_h.front() + (0.15 * d - c.unload_h.front()) * (1 - i / 10.0);
      t.approach.push_back(h), t.force.push_back(c.unloading_force(h));
    }
    estimate_noise(t);
    tests.push_back(t);
  }
  FemRunner runner(options());
  FemPlateModel model(runner);
  MaterialFitOptions fit_options;
  fit_options.verbose = false;
  const auto fit = fit_material(tests, model, {1.3e9, 0.3, 4e6, 8e7}, fit_options);
  EXPECT_NEAR(fit.material.youngs_modulus / 1e9, 1.0, 0.01);
  EXPECT_NEAR(fit.material.yield_stress / 5e6, 1.0, 0.01);
  EXPECT_NEAR(fit.material.hardening_modulus / 5e7, 1.0, 0.03);
  EXPECT_GT(runner.processes_started(), 10);
}

}  // namespace
}  // namespace greenbody::calibrate
