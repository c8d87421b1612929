// The material fit: reads plate tests, estimates their noise, starts from a
// physically based guess, recovers known parameters with honest standard
// errors, and reports (not crashes on) parameters the data cannot determine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "analytic_plate_model.h"
#include "calibrate/material/material_fit.h"
#include "common/errors.h"

namespace greenbody::calibrate {
namespace {

const J2Material truth{1.0e9, 0.3, 5.0e6, 50e6};  // the bundled data's true values

// Synthetic tests sampled like shared/reference/granule-tests: 60 loading
// points uniform in h^0.75, 20 unloading, noise F (1 + 0.015 N) + 0.003 F_max N.
std::vector<PlateTest> synthetic_tests(double h_max_over_d, unsigned seed, const J2Material& material = truth) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<PlateTest> tests;
  int k = 0;
  for (const double d : {90e-6, 100e-6, 112e-6}) {
    PlateTest t;
    t.id = "S" + std::to_string(++k);
    t.diameter = d;
    const PlateCurve c = testing::AnalyticPlateModel::curve({material, d, h_max_over_d * d});
    const double h_max = h_max_over_d * d;
    const double F_max = c.load_F.back();
    for (int i = 1; i <= 60; ++i) {
      const double h = h_max * std::pow(i / 60.0, 1 / 0.75);
      t.approach.push_back(h);
      t.force.push_back(c.loading_force(h));
    }
    for (int i = 1; i <= 20; ++i) {
      const double h = c.unload_h.front() + (h_max - c.unload_h.front()) * (1 - i / 20.0);
      t.approach.push_back(h);
      t.force.push_back(c.unloading_force(h));
    }
    for (double& F : t.force) F = std::max(0.0, F * (1 + 0.015 * N(rng)) + 0.003 * F_max * N(rng));
    t.peak = 59;
    estimate_noise(t);
    tests.push_back(t);
  }
  return tests;
}

// Two fits of the same data that stop by different rules land on the same
// parameters, within a tenth of a standard error.
void expect_same_parameters_within_a_tenth_of_an_error(const MaterialFitResult& fit,
                                                       const MaterialFitResult& reference) {
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& p = fit.parameters[k];
    std::printf("%-22s %.6e vs %.6e (standard error %.3e)\n", p.name.c_str(), p.value,
                reference.parameters[k].value, p.standard_error);
    EXPECT_LT(std::abs(p.value - reference.parameters[k].value), 0.1 * p.standard_error) << p.name;
  }
}

TEST(MaterialFit, NoiseEstimateFindsTheSynthesizedNoise) {
  const auto tests = synthetic_tests(0.15, 1);
  for (const auto& t : tests) {
    // At F_max the model says sqrt(0.015^2 + 0.003^2) F_max = 0.0153 F_max.
    EXPECT_NEAR(t.noise[t.peak] / t.F_max(), 0.0153, 0.006) << t.id;
  }
}

TEST(MaterialFit, RecoversKnownParametersWithinTheirStandardErrors) {
  const auto tests = synthetic_tests(0.15, 2);
  testing::AnalyticPlateModel model;
  MaterialFitOptions options;
  options.verbose = false;
  const auto fit = fit_material(tests, model, options);
  std::cout << fit.termination << "\n";
  ASSERT_TRUE(fit.identifiable);
  const double truth_values[3] = {truth.youngs_modulus, truth.yield_stress, truth.hardening_modulus};
  for (int k = 0; k < 3; ++k) {
    const auto& p = fit.parameters[k];
    std::cout << p.name << ": initial " << p.initial << ", fit " << p.value << " +- " << p.standard_error
              << ", true " << truth_values[k] << "\n";
    EXPECT_TRUE(std::isfinite(p.standard_error) && p.standard_error > 0);
    EXPECT_LT(std::abs(p.value - truth_values[k]), 4 * p.standard_error) << p.name;
    EXPECT_LT(std::abs(p.value / truth_values[k] - 1), k == 2 ? 0.25 : 0.05) << p.name;
  }
  for (const auto& r : fit.residuals) {
    EXPECT_LT(r.rms_relative, 0.03) << r.id;  // at the noise level
    EXPECT_LT(r.rms_scaled, 1.6) << r.id;
  }
}

TEST(MaterialFit, StopsAtConvergenceWithTheSameResult) {
  // The convergence test (relative parameter change, relative cost decrease)
  // ends the fit once steps change nothing that matters: fewer model runs
  // than running on to Ceres' own tolerances (both 0 here), and the same
  // parameters to a small fraction of their standard errors.
  const auto tests = synthetic_tests(0.15, 2);
  testing::AnalyticPlateModel model;
  MaterialFitOptions options;
  options.verbose = false;
  options.max_iterations = 30;
  const auto fit = fit_material(tests, model, options);
  MaterialFitOptions ceres_only = options;
  ceres_only.parameter_tolerance = 0;
  ceres_only.cost_tolerance = 0;
  ceres_only.step_tolerance = 0;
  const auto reference = fit_material(tests, model, ceres_only);
  std::printf("stopped: %s, %d iterations, %d runs; Ceres' tolerances: %s, %d iterations, %d runs\n",
              fit.termination.c_str(), fit.iterations, fit.model_runs, reference.termination.c_str(),
              reference.iterations, reference.model_runs);
  EXPECT_EQ(fit.termination.rfind("converged: ", 0), 0u) << fit.termination;
  EXPECT_LT(fit.model_runs, reference.model_runs);
  expect_same_parameters_within_a_tenth_of_an_error(fit, reference);
}

// Counts the points of every batch the fit sends (a point = one run per
// test) and spoils the first candidate after the start: its forces doubled,
// Levenberg-Marquardt must reject that step.
class RejectFirstCandidate : public PlateTestModel {
 public:
  explicit RejectFirstCandidate(std::size_t tests) : tests_(tests) {}
  std::string name() const override { return "analytic, first candidate spoilt"; }
  std::vector<PlateCurve> run(const std::vector<PlateRun>& batch) override {
    points.push_back(batch.size() / tests_);
    auto curves = analytic_.run(batch);
    if (points.size() == 2 && points.back() == 1)  // the start's Jacobian, then the first candidate
      for (auto& c : curves)
        for (auto* F : {&c.load_F, &c.unload_F})
          for (double& x : *F) x *= 2;
    return curves;
  }
  std::vector<std::size_t> points;  // per batch

 private:
  std::size_t tests_;
  testing::AnalyticPlateModel analytic_;
};

TEST(MaterialFit, ARejectedStepCostsOnePointNotAJacobian) {
  // Ceres evaluates a trust-region candidate without Jacobians: the fit must
  // then run the model at that one point (one run per test diameter; the FE
  // model shares one run among diameters at equal h_max/R), not the
  // central-difference batch of 1 + 2 x 3 points. The Jacobian batch follows
  // only an accepted candidate, so: batches of 7 points = start + accepted
  // steps + the covariance at the solution; batches of 1 point = candidates
  // (one per iteration after the start) + the residuals at the solution.
  const auto tests = synthetic_tests(0.15, 2);
  RejectFirstCandidate model(tests.size());
  MaterialFitOptions options;
  options.verbose = false;
  J2Material start = truth;  // away from the optimum: the fit has to take steps
  start.youngs_modulus *= 1.3;
  start.yield_stress *= 0.8;
  start.hardening_modulus *= 1.5;
  const auto fit = fit_material(tests, model, start, options);
  ASSERT_GE(model.points.size(), 3u);
  EXPECT_EQ(model.points[0], 7u);  // the start: residuals and Jacobian
  EXPECT_EQ(model.points[1], 1u);  // the spoilt candidate
  EXPECT_EQ(model.points[2], 1u) << "the rejected step was followed by a Jacobian batch";
  EXPECT_GE(fit.rejected_steps, 1);
  std::size_t jacobian_batches = 0, single_points = 0, runs = 0;
  for (const std::size_t p : model.points) {
    EXPECT_TRUE(p == 1 || p == 7) << p << " points in one batch";
    (p == 7 ? jacobian_batches : single_points) += 1;
    runs += p * tests.size();
  }
  const int accepted = fit.iterations - 1 - fit.rejected_steps;
  std::printf("%s; %d iterations, %d rejected; batches: %zu of 7 points, %zu of 1; %d runs\n", fit.termination.c_str(),
              fit.iterations, fit.rejected_steps, jacobian_batches, single_points, fit.model_runs);
  EXPECT_EQ(jacobian_batches, static_cast<std::size_t>(1 + accepted + 1));
  EXPECT_EQ(single_points, static_cast<std::size_t>(fit.iterations - 1 + 1));
  EXPECT_EQ(static_cast<std::size_t>(fit.model_runs), runs);
  // The spoilt step cost the fit nothing but its one point: it still converges.
  EXPECT_EQ(fit.termination.rfind("converged: ", 0), 0u) << fit.termination;
  EXPECT_LT(std::abs(fit.material.youngs_modulus / truth.youngs_modulus - 1), 0.05);
}

// The analytic stand-in with a cost that is rough on a small scale, as the FE
// model's is (its load steps and mesh make a curve move by jumps that do not
// follow a small parameter change): every curve's forces scaled by
// 1 + roughness u, u in [-1, 1) a deterministic hash (splitmix64; Steele, Lea
// & Flood 2014) of the material's E, sigma_y0 and H bits, the same for the
// same material.
class RoughPlateModel : public PlateTestModel {
 public:
  explicit RoughPlateModel(double roughness) : roughness_(roughness) {}
  std::string name() const override { return "analytic, rough"; }
  std::vector<PlateCurve> run(const std::vector<PlateRun>& batch) override {
    auto curves = analytic_.run(batch);
    for (std::size_t k = 0; k < batch.size(); ++k) {
      const double s = 1 + roughness_ * jitter(batch[k].material);
      for (auto* F : {&curves[k].load_F, &curves[k].unload_F})
        for (double& x : *F) x *= s;
    }
    return curves;
  }

 private:
  static double jitter(const PlateMaterial& m) {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (const double v : {m.youngs_modulus, m.yield_stress, m.hardening_modulus}) {
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      h ^= bits;
      h += 0x9e3779b97f4a7c15ull;
      h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
      h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
      h ^= h >> 31;
    }
    return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
  }
  double roughness_;
  testing::AnalyticPlateModel analytic_;
};

TEST(MaterialFit, RejectedCandidatesBelowTheParameterToleranceEndTheFit) {
  // The FE tail (bench/calibrate/README.md): near the optimum every
  // Gauss-Newton candidate is rejected on the rough cost, Levenberg-Marquardt
  // shrinks its step until it is far below what the curves resolve, and the
  // fit runs a candidate per shrink. With the rule, the first rejected
  // candidate that moves no parameter by more than parameter_tolerance ends
  // the fit at the accepted point. Roughness 1 % of the force: the size of the
  // FE curves' jumps against the noise here (1.5 % of F). Measured
  // (2026-12-13): the rule ends the fit at iteration 8 after 4 rejections in a
  // row, 90 model runs against 96 without it (Ceres' own step-norm tolerance
  // ends that one after 8 rejections), parameters identical.
  const auto tests = synthetic_tests(0.15, 2);
  RoughPlateModel model(0.01);
  MaterialFitOptions options;
  options.verbose = false;
  options.max_iterations = 50;
  const auto fit = fit_material(tests, model, options);
  MaterialFitOptions without_rule = options;
  without_rule.stop_on_small_rejected_steps = false;
  const auto reference = fit_material(tests, model, without_rule);
  std::printf("with the rule: %s, %d iterations (%d rejected), %d runs; without: %s, %d iterations (%d rejected), "
              "%d runs\n",
              fit.termination.c_str(), fit.iterations, fit.rejected_steps, fit.model_runs,
              reference.termination.c_str(), reference.iterations, reference.rejected_steps, reference.model_runs);
  EXPECT_NE(fit.termination.find("rejected candidate"), std::string::npos) << fit.termination;
  EXPECT_GE(fit.rejected_steps, 2);
  EXPECT_LT(fit.model_runs, reference.model_runs);
  expect_same_parameters_within_a_tenth_of_an_error(fit, reference);
}

TEST(MaterialFit, ReportsParametersTheDataCannotDetermine) {
  // Purely elastic tests: the yield stress and hardening leave no trace.
  auto tests = synthetic_tests(1e-5, 3);
  testing::AnalyticPlateModel model;
  MaterialFitOptions options;
  options.verbose = false;
  options.max_iterations = 5;
  MaterialFitResult fit;
  ASSERT_NO_THROW(fit = fit_material(tests, model, truth, options));
  EXPECT_FALSE(fit.identifiable);
  EXPECT_FALSE(fit.identifiability_note.empty());
  EXPECT_TRUE(std::isinf(fit.parameters[1].standard_error));
}

TEST(MaterialFit, PorousAlphaTheCurvesDoNotSeeIsReportedNotIdentifiable) {
  // The analytic stand-in has no pressure-dependent yield: its curves do not
  // depend on alpha, so the porous fit's Jacobian has a zero column. alpha
  // must come out "not identifiable" (+inf), the others with finite errors at
  // the J2 truth, and compare must keep J2 (same cost, one parameter more).
  const auto tests = synthetic_tests(0.15, 2);
  testing::AnalyticPlateModel model;
  MaterialFitOptions options;
  options.verbose = false;
  options.model = MaterialModel::deshpande_fleck;
  PlateMaterial start = truth;
  start.model = MaterialModel::deshpande_fleck;
  start.yield_surface_alpha = 1.0;
  MaterialFitResult fit;
  ASSERT_NO_THROW(fit = fit_material(tests, model, start, options));
  ASSERT_EQ(fit.parameters.size(), 4u);
  EXPECT_EQ(fit.parameters[3].name, "yield_surface_alpha");
  EXPECT_FALSE(fit.parameters[3].identifiable);
  EXPECT_TRUE(std::isinf(fit.parameters[3].standard_error));
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.identifiability_note.find("yield_surface_alpha"), std::string::npos) << fit.identifiability_note;
  for (int k = 0; k < 3; ++k) {
    const auto& p = fit.parameters[static_cast<std::size_t>(k)];
    EXPECT_TRUE(p.identifiable && std::isfinite(p.standard_error) && p.standard_error > 0) << p.name;
  }
  const ModelComparison c = compare_models(tests, model, options, truth);
  EXPECT_EQ(c.better, MaterialModel::j2);
  // Same curves, so the same cost to the fit's tolerance; BIC = 2 cost + k ln n.
  EXPECT_NEAR(c.bic_deshpande_fleck - c.bic_j2, std::log(240.0), 0.05 * std::log(240.0));
}

// A ranking against a fit that stopped at max_iterations is reported as not
// decided (an unconverged cost only bounds what its model can do from above);
// with the budget to converge the same comparison is decisive.
TEST(MaterialFit, CompareAgainstAnUnconvergedFitIsNotDecisive) {
  const auto tests = synthetic_tests(0.15, 2);
  testing::AnalyticPlateModel model;
  MaterialFitOptions options;
  options.verbose = false;
  J2Material far = truth;
  far.youngs_modulus *= 1.6;
  far.yield_stress *= 0.6;
  far.hardening_modulus *= 1.8;
  options.max_iterations = 1;
  const ModelComparison bounded = compare_models(tests, model, options, far);
  EXPECT_FALSE(bounded.j2.converged) << bounded.j2.termination;
  EXPECT_FALSE(bounded.decisive()) << "j2 " << bounded.j2.termination << "; deshpande_fleck "
                                   << bounded.deshpande_fleck.termination;
  options.max_iterations = 50;
  const ModelComparison full = compare_models(tests, model, options, far);
  EXPECT_TRUE(full.j2.converged) << full.j2.termination;
  EXPECT_TRUE(full.deshpande_fleck.converged) << full.deshpande_fleck.termination;
  EXPECT_EQ(full.better, MaterialModel::j2);
  EXPECT_TRUE(full.decisive());
}

// A parameter the tests resolve only to worse than its own size is not
// identifiable, whichever it is, not only alpha: a nearly perfectly plastic
// granule (H = 1e4 Pa = 0.002 sigma_y0: its hardening adds < 0.03 % to the
// force at h/D = 0.15, against 1.5 % noise per sample) leaves H with a finite
// standard error larger than H, while E and sigma_y0 stay resolved.
TEST(MaterialFit, AParameterWhoseErrorExceedsItsValueIsNotIdentifiable) {
  J2Material soft = truth;
  soft.hardening_modulus = 1e4;
  const auto tests = synthetic_tests(0.15, 2, soft);
  testing::AnalyticPlateModel model;
  MaterialFitOptions options;
  options.verbose = false;
  MaterialFitResult fit;
  ASSERT_NO_THROW(fit = fit_material(tests, model, soft, options));
  ASSERT_EQ(fit.parameters.size(), 3u);
  for (const auto& p : fit.parameters) std::cout << p.name << " " << p.value << " +- " << p.standard_error << "\n";
  const FittedParameter& H = fit.parameters[2];
  EXPECT_EQ(H.name, "hardening_modulus_Pa");
  EXPECT_TRUE(std::isfinite(H.standard_error)) << "the covariance exists: rank is not the reason";
  EXPECT_GT(H.standard_error, H.value);
  EXPECT_FALSE(H.identifiable);
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.identifiability_note.find("hardening_modulus_Pa is not identifiable: its standard error"),
            std::string::npos) << fit.identifiability_note;
  for (int k = 0; k < 2; ++k) {
    const auto& p = fit.parameters[static_cast<std::size_t>(k)];
    EXPECT_TRUE(p.identifiable) << p.name;
    EXPECT_LT(p.standard_error, 0.1 * p.value) << p.name;
    EXPECT_EQ(fit.identifiability_note.find(p.name), std::string::npos) << fit.identifiability_note;
  }
}

TEST(MaterialFit, InitialGuessOnTheIndependentCalculixDataIsClose) {
  // shared/reference/granule-tests, copied into examples/: CalculiX plate tests
  // of E = 1 GPa, sigma_y0 = 5 MPa, H = 50 MPa with noise.
  const auto tests = read_plate_tests(std::string(GREENBODY_SOURCE_DIR) +
                                      "/examples/powder_A/granule_tests/plate_tests.csv");
  ASSERT_EQ(tests.size(), 3u);
  const J2Material guess = initial_guess(tests, 0.3);
  std::cout << "initial guess: E " << guess.youngs_modulus << ", sigma_y0 " << guess.yield_stress << ", H "
            << guess.hardening_modulus << "\n";
  EXPECT_NEAR(std::log(guess.youngs_modulus / 1e9), 0.0, std::log(2.0));
  EXPECT_NEAR(std::log(guess.yield_stress / 5e6), 0.0, std::log(2.0));
}

TEST(MaterialFit, PlateTestReaderRejectsInterleavedTests) {
  const std::string dir = std::string(GREENBODY_BINARY_DIR) + "/test-scratch";
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/interleaved.csv";
  std::ofstream(file) << "test_id,granule_diameter_m,approach_m,force_N\nA,1e-4,0,0\nB,1e-4,0,0\nA,1e-4,1e-6,1e-3\n";
  try {
    read_plate_tests(file);
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("interleaved.csv:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("keep the rows of one test together"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace greenbody::calibrate
