#pragma once
// The granule fracture threshold of fracture tests, in the DEM's criterion:
// one implementation for `greenbody-calibrate material --fractures` and
// `law --fractures` (and so `all`). FE plate runs at the identified material,
// one per distinct granule diameter up to just past its deepest fracture
// approach; the criterion value at each measured fracture from the run's
// granule_stress.csv (granule_strength.h fracture_state); the Weibull modulus
// and scale by maximum likelihood with the DEM's size law (fit_weibull_forces).
//
// The FE runs go through FemRunner, keyed by their complete overrides: the
// same fracture tests, [fracture] settings, [fem] refinement and material.toml
// give the same runs, so `law` after `material` on one FE cache (as in `all`)
// starts none of them again — it takes the material step's runs over.
#include <filesystem>
#include <string>
#include <vector>

#include "calibrate/fem_runner.h"
#include "calibrate/law/granule_strength.h"
#include "common/atomic_file.h"
#include "common/case_file.h"
#include "common/law_file.h"

namespace greenbody::calibrate {

// Adds [fracture] (volume_scaling, reference_diameter_m, plate_friction, load_steps).
void add_fracture_table(config::Schema& schema);

// inputs.fractures of the case, read and checked (granule_strength.h
// read_fracture_tests: columns, numbers, ranges, the approach the FE plate run
// reaches); empty when the key is empty. The file is relative to the case.
struct FractureInputs {
  std::filesystem::path file;
  std::vector<FractureTest> tests;
};
FractureInputs read_fracture_inputs(const config::Case& c);

// What the FE plate runs and the Weibull fit take from the case.
struct FractureFitSettings {
  std::vector<std::string> material_overrides;  // fem --set of the identified [material] (material_overrides())
  double plate_friction = 0.3;                   // Coulomb friction at the plates of the fracture tests
  int load_steps = 40;                           // of each FE plate run
  double reference_diameter = 100e-6;            // D_ref of the scale F_0 [m]
  bool volume_scaling = true;                    // k = 2 - 3/m (Weibull 1951), else k = 2
};
// From [fracture]: plate_friction, unless set, is tests.plate_friction when the
// case has it (the fracture tests are plate tests on the same machine);
// reference_diameter_m = 0 is 2 pair.radius_m when the case has [pair] (law,
// all), else the geometric mean diameter of the tests (material).
FractureFitSettings fracture_fit_settings(const config::Case& c, const std::vector<FractureTest>& tests,
                                          std::vector<std::string> material_overrides);

struct FractureThreshold {
  std::vector<FractureTest> tests;
  std::vector<FractureState> states;  // per test, at its fracture approach
  WeibullForceFit weibull;            // of states[i].equivalent_force, scale F_0 [N] at reference_diameter
  double reference_diameter = 0;      // [m]
  int fe_runs = 0;                    // plate runs (one per distinct diameter)
  int fe_started = 0, fe_cached = 0;  // of those: processes started, taken from the FE cache
  // F_eq,i (D_ref/D_i)^k: each test's criterion value brought to D_ref by the
  // fitted size law; Weibull(m, F_0) distributed if the law holds (the probability plot's abscissa).
  double at_reference(std::size_t i) const;
};

// Above this relative standard error SE(m)/m the fracture tests do not
// determine the Weibull modulus. Why 0.3: the MLE's asymptotic SE is
// ~0.78 m / sqrt(n) (Fisher information of the Weibull shape, sqrt(6)/pi =
// 0.78), so SE/m <= 0.3 needs n >= ~7 tests, and then the ~95 % interval
// m (1 +- 0.6) still separates a brittle scatter (m ~ 5) from a narrow one
// (m ~ 20); above it the interval spans both (the bundled 3 tests: m = 39 +- 19,
// true 8) and, the MLE being biased high for few tests (Thoman, Bain & Antle
// 1969), the DEM would draw nearly equal thresholds. (ASTM C1239 asks for
// >= 30 specimens to estimate m.)
inline constexpr double max_identifiable_modulus_relative_se = 0.3;

// SE(m)/m of the fit (+inf when the SE is infinite or m <= 0).
double modulus_relative_standard_error(const WeibullFit& w);
// contact_law.h5 /fracture of the threshold: the DEM's criterion, the Weibull
// modulus and scale, size law, and whether the modulus is identifiable.
io::FractureModel fracture_model(const FractureThreshold& f);

// The FE plate jobs of the tests (fem --set overrides, one per distinct diameter).
std::vector<std::vector<std::string>> fracture_plate_jobs(const std::vector<FractureTest>& tests,
                                                          const FractureFitSettings& settings);
// Runs (or takes from the cache) the plate runs, evaluates the criterion at every test, fits the Weibull law.
// `who` starts the progress lines ("material", "law").
FractureThreshold fit_fracture_threshold(const std::vector<FractureTest>& tests, FemRunner& runner,
                                         const FractureFitSettings& settings, const std::string& who);

// OUT/fracture_criterion.csv: per test the FE state at its fracture approach.
void write_fracture_criterion(const io::OutputDir& out, const FractureThreshold& f);
// OUT/fracture.toml: the threshold as in contact_law.h5 /fracture, with
// standard errors, covariance and where it came from (`source` lines).
std::string fracture_toml(const FractureThreshold& f, const std::string& source);

}  // namespace greenbody::calibrate
