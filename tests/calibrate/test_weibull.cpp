// The Weibull fracture threshold: maximum likelihood with volume scaling on
// synthetic samples of known shape and scale, its Fisher-information standard
// errors, and its small-sample bias; the criterion on the bundled data.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "calibrate/law/granule_strength.h"
#include "common/errors.h"

namespace greenbody::calibrate {
namespace {

constexpr double m_true = 8, scale_true = 4e6, D_ref = 100e-6;

// Inverse CDF of P_f = 1 - exp(-(D/D_ref)^3 (sigma/sigma_0)^m).
void draw(std::mt19937_64& rng, int n, bool scaling, std::vector<double>& sigma, std::vector<double>& D) {
  std::uniform_real_distribution<double> u(0.0, 1.0), size(80e-6, 120e-6);
  sigma.clear(), D.clear();
  for (int i = 0; i < n; ++i) {
    D.push_back(size(rng));
    const double w = scaling ? std::pow(D.back() / D_ref, 3) : 1.0;
    sigma.push_back(scale_true * std::pow(-std::log(1 - u(rng)) / w, 1 / m_true));
  }
}

TEST(Weibull, LargeSampleMleLiesWithinItsStandardErrors) {
  std::mt19937_64 rng(20151);
  std::vector<double> sigma, D;
  draw(rng, 500, true, sigma, D);
  const WeibullFit f = fit_weibull(sigma, D, D_ref, true);
  EXPECT_NEAR(f.modulus, m_true, 2.5 * f.modulus_se);
  EXPECT_NEAR(f.scale, scale_true, 2.5 * f.scale_se);
  // Expected information after profiling out sigma_0: var(m) -> m^2 / (n (pi^2/6 + var ln w)),
  // w = (D/D_ref)^3 (6 m^2/(pi^2 n) without size variation, Cohen 1965); known sizes add information.
  double mean = 0, var = 0;
  for (double d : D) mean += 3 * std::log(d / D_ref) / static_cast<double>(D.size());
  for (double d : D) var += std::pow(3 * std::log(d / D_ref) - mean, 2) / static_cast<double>(D.size());
  EXPECT_NEAR(f.modulus_se / (f.modulus / std::sqrt(500 * (M_PI * M_PI / 6 + var))), 1.0, 0.1);
  EXPECT_NEAR(f.size_exponent(), -3 / f.modulus, 1e-12);
  // Ignoring the size effect of sizes that do vary biases m low: the scatter of sizes adds to that of strength.
  EXPECT_LT(fit_weibull(sigma, D, D_ref, false).modulus, f.modulus);
}

TEST(Weibull, SmallSamplesAreBiasedHighAsTheLiteratureSaysAndCoveredByTwoStandardErrors) {
  // n = 10: the MLE of m is biased high, by a factor 1/0.86 ~ 1.16 (ASTM C1239
  // unbiasing factor); 2000 replicates give the mean to +-1 %.
  std::mt19937_64 rng(7);
  std::vector<double> sigma, D;
  double mean_ratio = 0;
  int covered = 0;
  const int replicates = 2000;
  for (int r = 0; r < replicates; ++r) {
    draw(rng, 10, false, sigma, D);
    const WeibullFit f = fit_weibull(sigma, D, D_ref, false);
    mean_ratio += f.modulus / m_true / replicates;
    covered += std::abs(f.modulus - m_true) < 2 * f.modulus_se;
  }
  std::printf("n = 10: mean m_hat/m = %.3f, |m_hat - m| < 2 se in %.1f %% of the replicates\n", mean_ratio,
              100.0 * covered / replicates);
  EXPECT_NEAR(mean_ratio, 1.16, 0.04);
  EXPECT_GT(covered, 0.85 * replicates);
}

TEST(Weibull, EqualStrengthsAreNotIdentifiable) {
  const WeibullFit f = fit_weibull({1e6, 1e6, 1e6}, {1e-4, 1e-4, 1e-4}, D_ref, true);
  EXPECT_TRUE(std::isinf(f.modulus_se));
}

TEST(Weibull, BundledFractureData) {
  // examples/powder_A: three granules, force at h = 0.12 D times a Weibull
  // factor of shape 8 (F ~ D^2 at equal h/D: no size effect in the stress).
  const auto tests = read_fracture_tests(std::string(GREENBODY_SOURCE_DIR) +
                                         "/examples/powder_A/granule_tests/fractures.csv");
  ASSERT_EQ(tests.size(), 3u);
  std::vector<double> sigma, D;
  for (const auto& t : tests) sigma.push_back(fracture_stress(t)), D.push_back(t.diameter);
  EXPECT_NEAR(sigma[1], 3.114346e-02 / (M_PI * 50e-6 * 50e-6), 1.0);
  for (const bool scaling : {true, false}) {
    const WeibullFit f = fit_weibull(sigma, D, D_ref, scaling);
    std::printf("bundled fractures, volume scaling %s: m = %.3g +- %.2g, sigma_0 = %.4g +- %.2g Pa\n",
                scaling ? "on " : "off", f.modulus, f.modulus_se, f.scale, f.scale_se);
    EXPECT_GT(f.modulus, 0);
    EXPECT_TRUE(std::isfinite(f.modulus_se));
  }
}

TEST(Weibull, FractureCsvErrorsNameFileAndLine) {
  const auto file = std::filesystem::temp_directory_path() / "greenbody_bad_fractures.csv";
  std::ofstream(file) << "test_id,granule_diameter_m,fracture_force_N,fracture_approach_m\nA,1e-4,0.03,1e-5\nB,1e-4,nan,1e-5\n";
  try {
    read_fracture_tests(file);
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":3"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace greenbody::calibrate
