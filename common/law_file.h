#pragma once
// contact_law.h5, schema version 1 (DESIGN.md, "Files that the tools exchange").
//
// This is the plain data model of the file; write_law_file() / read_law_file()
// map it to HDF5 and back. read_law_file() validates everything it reads and
// throws greenbody::io::InputError naming the file, the object and the fix.
//
// Layout (every dataset and group carries a `units` / `description` attribute):
//   /                       attrs: schema_version (int), law_family, units,
//                                  tool_version, git_revision, created_utc,
//                                  source_data_sha256, case_sha256, command
//   /parameters             names (string[n]), values[n], standard_errors[n],
//                           covariance[n][n], units (string[n])
//   /tables                 attrs: reference_stress_Pa, reference_radius_m,
//                                  youngs_modulus_Pa, poisson_ratio, interpolation
//                           h_over_R[m]  (uniform in log10, ascending; the same
//                                         grid serves h/R and h_max/R)
//                           loading_force[m], loading_contact_radius[m],
//                           residual_approach[m], unloading_force_exponent[m],
//                           unloading_radius_exponent[m], pull_off_force[m],
//                           bond_energy_J_per_m2[m], tangential_bond_force[m]
//   /fe_runs/<name>         h_m[k], F_N[k], a_m[k], phase[k] (int, see FePhase)
//                           attrs: radius_m, h_max_over_R, case_sha256,
//                                  role ("fit": the law was fitted to it;
//                                  "held_out": run only to check the law
//                                  between the fitted runs; a file without
//                                  the attribute, older, reads as "fit")
//   /fit                    runs (string[r]), branches (string[b]),
//                           rms[r][b] (relative), tolerance[b]
//   /fracture               attrs: criterion, weibull_modulus, scale (in
//                           scale_units: "N" or "Pa"), scale_units,
//                           reference_diameter_m, size_exponent: a granule of
//                           diameter D fails with probability
//                           1 - exp(-(c/scale(D))^weibull_modulus) at criterion
//                           value c, scale(D) = scale (D/reference_diameter_m)^size_exponent
//                           (volume scaling: size_exponent = -3/weibull_modulus).
//                           Their standard errors and covariance, when fitted,
//                           are /parameters "weibull_modulus", "weibull_scale_<unit>".
//                           Optional attrs (absent in older files: identifiable,
//                           SE unknown): modulus_identifiable (int 0|1: whether the
//                           tests determine the modulus, greenbody-calibrate:
//                           SE(m)/m <= 0.3), modulus_relative_standard_error
//                           (SE(m)/m, >= 0 or +inf; 0 = not recorded).
//
// What the reader accepts (and write_law_file() checks by reading its
// temporary file back before publishing it):
//   - schema_version == law_schema_version; law_family one of "tabulated",
//     "hertz_mindlin", "elastic_plastic_adhesive". The two preset families
//     record only their parameters: their /tables may be an empty group (and
//     LawTables is then default); "tabulated" needs the full table.
//   - No NaN or inf anywhere, except +inf in standard_errors (not identifiable).
//   - Shapes agree: n parameters, m grid points (m >= 2), k samples per run,
//     rms is runs x branches. h_over_R > 0 and strictly ascending; forces,
//     radii, energies in /tables are >= 0 (pull-off and tangential bond force
//     are magnitudes) and residual_approach[i] < h_over_R[i]; a_m >= 0; phase
//     in 0..3; an FE run's role "fit" or "held_out"; radius_m, h_max_over_R, the reference values and E > 0,
//     -1 < poisson_ratio <= 0.5.
//   - /fe_runs and /fit may be empty groups. A fracture criterion of ""
//     means none; otherwise weibull_modulus, scale, reference_diameter_m > 0.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace greenbody::io {

inline constexpr int law_schema_version = 1;

struct Provenance {
  std::string tool_version;
  std::string git_revision;
  std::string created_utc;         // ISO 8601
  std::string source_data_sha256;  // of the granule-test / FE inputs, "" if none
  std::string case_sha256;         // of the effective case file
  std::string command;             // command line that made the file
};

struct FittedParameters {
  std::vector<std::string> names;
  std::vector<std::string> units;
  std::vector<double> values;
  std::vector<double> standard_errors;   // +inf = not identifiable (NaN is rejected)
  std::vector<double> covariance;        // row-major n*n
};

// The law sampled on one grid of dimensionless approach x = h/R_ref, R_ref = 2R*
// (= R for an equal pair). Forces are dimensionless, F/(sigma_ref R_ref^2);
// contact radius a/R_ref; residual approach h_r/R_ref. Entries at index i of the
// h_max-indexed columns (residual_approach ... tangential_bond_force) belong to
// h_max/R_ref = h_over_R[i]. bond_energy is the work of separation per unit
// bonded area in J/m^2 (a material constant, not scaled: it carries the
// cohesive length scale that breaks self-similarity).
struct LawTables {
  double reference_stress_Pa = 0;
  double reference_radius_m = 0;   // granule radius the table was made for
  double youngs_modulus_Pa = 0;    // for the tangential (Mindlin) stiffness and damping
  double poisson_ratio = 0;
  std::string interpolation = "loglog-linear";
  std::vector<double> h_over_R;
  std::vector<double> loading_force;
  std::vector<double> loading_contact_radius;
  std::vector<double> residual_approach;
  std::vector<double> unloading_force_exponent;
  std::vector<double> unloading_radius_exponent;
  std::vector<double> pull_off_force;
  std::vector<double> bond_energy_J_per_m2;
  std::vector<double> tangential_bond_force;
};

enum class FePhase : int { load = 0, unload = 1, reload = 2, tension = 3 };

inline constexpr const char* fe_run_fit = "fit";            // FeRun::role values
inline constexpr const char* fe_run_held_out = "held_out";

struct FeRun {
  double radius_m = 0;
  double h_max_over_R = 0;
  std::string case_sha256;
  std::string role = fe_run_fit;  // fe_run_fit or fe_run_held_out
  bool held_out() const { return role == fe_run_held_out; }
  std::vector<double> h_m, F_N, a_m;
  std::vector<int> phase;  // FePhase values
};

struct FitReport {
  std::vector<std::string> runs;
  std::vector<std::string> branches;
  std::vector<double> rms;        // row-major runs x branches, relative RMS
  std::vector<double> tolerance;  // per branch
};

struct FractureModel {
  std::string criterion;           // e.g. "equatorial_mean_axial_stress" (F/(pi R^2)), "" = none
  double weibull_modulus = 0;
  double scale = 0;
  std::string scale_units;         // "N" or "Pa"
  double reference_diameter_m = 0;
  double size_exponent = 0;
  // Whether the fracture tests determine weibull_modulus (calibrate sets 0
  // when SE(m)/m is too large, calibrate/fracture_fit.h); the DEM then takes
  // the scale but not the modulus unless the crush case asks for it.
  bool modulus_identifiable = true;
  double modulus_relative_standard_error = 0;  // SE(m)/m; +inf: not estimable; 0: not recorded
};

struct LawFile {
  int schema_version = law_schema_version;
  std::string law_family = "tabulated";
  std::string units = "SI (m, N, Pa, J); tables dimensionless: h/R_ref, F/(sigma_ref R_ref^2)";
  Provenance provenance;
  FittedParameters parameters;
  LawTables tables;
  std::map<std::string, FeRun> fe_runs;
  FitReport fit;
  FractureModel fracture;
};

// Writes `law` to "<file>.tmp-<pid>" in the same directory, reads that back
// through the reader's checks, flushes it to disk and renames it over `file`, so
// `file` is either the previous version or the complete new one. On any failure
// (unwritable directory, invalid law, rename refused) throws OutputError and
// removes the temporary file.
void write_law_file(const std::filesystem::path& file, const LawFile& law);
// Reads and validates (see above); throws InputError naming the file, the object,
// what was expected and how to fix it.
LawFile read_law_file(const std::filesystem::path& file);

}  // namespace greenbody::io
