#pragma once
// Particle fracture (issue 6, point 4; README "Particle fracture").
//
// Criterion, evaluated after every step on every intact granule: its
// Love–Weber average stress sigma (Engine::love_weber_stress: branch vectors
// to the contact points, the undeformed volume V = 4/3 pi R^3) gives the
// equivalent plate-test force
//   F_eq = (2 pi R^2 / 3) (sigma_1 - sigma_3),
// sigma_1 >= sigma_2 >= sigma_3 the principal stresses. Between two plates,
// each contact at approach delta (plate approach h = 2 delta), sigma =
// diag(0, 0, -F (2R - h)/V), so F_eq = F (1 - h/2R) = F H/(2R), H the plate
// gap: the same as calibrate's F_eq of the FE granule, sigma_LW,zz = -F H/V
// (fem/granule_stress.h, calibrate/law/granule_strength.h). A granule
// squeezed equally from all sides (sigma_1 = sigma_3) does not split: it is
// the stress difference, the diametral loading, that opens the tensile crack
// of a crushed granule (Hiramatsu & Oka 1966; Brazilian-test mechanics).
//
// Threshold: granule i fractures when F_eq >= F_eq,i. Its fracture force in a
// plate test is
//   F_f,i = F_0 (R_i / R_ref)^k w_i,
// F_0 of a granule of radius R_ref, k the size exponent (k = 2: the same
// strength F/R^2 at every size; Weibull's weakest link gives k = 2 - 3/m),
// w_i = 1, or with a Weibull modulus m > 0 a seeded draw of the Weibull
// distribution P(w) = 1 - exp(-w^m) scaled so F_0 is its 63 % quantile
// (Weibull 1951; McDowell & Bolton 1998 for crushable grains). What F_0 is
// (FractureSettings::measure):
//  - plate_test_force (the case's fracture.force_N): the fracture force
//    measured in a single-granule plate test. The criterion value is what
//    this DEM's own plate test gives at that force: the law's wall contact
//    (each side flattened by delta, DESIGN.md) loaded to F_L(delta) = F_f,i,
//    F_eq,i = F_f,i (1 - delta/R_i). A single granule between platens then
//    breaks at F_f,i, whatever the law.
//  - equivalent_plate_force (/fracture of contact_law.h5): F_0 is already a
//    criterion value, fitted by calibrate on the FE plate-test stress at the
//    measured fracture approach; the granule then breaks where the FE says
//    (at the measured force as far as the law's plate curve follows the FE's).
//
// Post-fracture behaviour (Engine::fracture_particle): the granule keeps its
// mass, size and place (no granule vanishes, mass is conserved); every bond
// it holds breaks and it bonds no more (the crack runs through its necks);
// each of its contact forces is capped at residual_fraction x its plate-test
// fracture force (the fragments still carry load, but no more than a fraction
// of what the whole granule did; Olsson & Larsson 2015 sec. 5 lower the
// load-bearing capacity of a fractured granule in the same spirit).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dem/engine/binary_io.h"
#include "dem/engine/engine.h"
#include "dem/law/contact_law.h"

namespace greenbody::dem {

// What FractureSettings::force (F_0) measures; see the top of this file.
enum class ThresholdMeasure {
  plate_test_force,        // the single-granule plate test's fracture force [N]
  equivalent_plate_force,  // the criterion's value F_eq [N] (calibrate, from the FE plate stress)
};

struct FractureSettings {
  bool enabled = true;
  double force = 0.03;              // F_0 [N], in `measure`
  ThresholdMeasure measure = ThresholdMeasure::plate_test_force;
  double reference_radius = 50e-6;  // R_ref [m]
  double size_exponent = 2.0;       // k
  double weibull_modulus = 0;       // m; 0 = every granule at F_0 (R/R_ref)^k
  std::uint64_t seed = 1;
  double residual_fraction = 0.1;   // contact force cap of a fractured granule / F_f,i
  // Where weibull_modulus came from, for the summary (crush fracture_settings):
  // "case", "law file", ...; "none: ..." when the law file's was refused.
  std::string weibull_modulus_source = "case";
};

// The criterion's name in /fracture of contact_law.h5 (scale in N): what
// greenbody-calibrate law --fractures writes and fracture.from_law_file takes.
inline constexpr const char* fracture_criterion_name = "love_weber_equivalent_plate_force";

// (2 pi R^2/3)(sigma_1 - sigma_3) of a Love–Weber stress.
double equivalent_plate_force(const Eigen::Matrix3d& stress, double radius);

// One granule of radius R between two platens in this DEM, each contact on the
// law's virgin loading branch (a wall: R2 -> inf) at approach delta (half the
// plate approach): the platen force F_L(delta) and the criterion's value
// F_eq = F_L(delta) (1 - delta/R) (what Engine::love_weber_stress and
// equivalent_plate_force give for it).
struct PlateTestPoint {
  double approach = 0;          // delta, each contact [m] (plate approach 2 delta)
  double force = 0;             // platen force [N]
  double equivalent_force = 0;  // F_eq [N]
};
// The point where the platen force reaches `force`, or (equivalent = true)
// where F_eq reaches it, solved on delta in (0, R/2]. Throws
// std::invalid_argument when the law does not get there by delta = R/2.
PlateTestPoint plate_test_point(const ContactLaw& law, double radius, double force, bool equivalent);

// Every granule's fracture force F_f,i = F_0 (R_i/R_ref)^k w_i in the
// measure of settings.force (deterministic for a seed; index order).
std::vector<double> draw_fracture_forces(const FractureSettings& settings, const std::vector<double>& radii);

class GranuleFracture {
 public:
  GranuleFracture() = default;
  // Draws every granule's threshold (deterministic for a seed; index order)
  // and brings it to the criterion's measure with the plate test of `law`
  // (the law the engine simulates with). Throws std::invalid_argument when a
  // plate-test force lies beyond what the law reaches (plate_test_point).
  GranuleFracture(const FractureSettings& settings, const std::vector<double>& radii, const ContactLaw& law);
  // The settings only; the thresholds come from load() (a resumed run: the
  // case's settings, the checkpoint's draws).
  explicit GranuleFracture(const FractureSettings& settings) : settings_(settings) {}
  // Fractures every intact granule at or above its threshold; returns how many
  // fractured in this call.
  long check(Engine& engine);
  // F_eq at which granule i fractures [N].
  double threshold(std::size_t i) const { return thresholds_[i]; }
  // The platen force at which granule i, alone between two platens, fractures
  // [N] (its F_f,i; residual_fraction of it caps its contact forces after).
  double plate_test_force(std::size_t i) const { return plate_forces_[i]; }
  // Largest F_eq / F_f over the intact granules in the last check.
  double largest_load_ratio() const { return largest_ratio_; }
  const FractureSettings& settings() const { return settings_; }
  void save(binary::Writer& out) const;
  void load(binary::Reader& in);

 private:
  FractureSettings settings_;
  std::vector<double> thresholds_, plate_forces_;
  std::vector<Eigen::Matrix3d> stress_;
  double largest_ratio_ = 0;
};

}  // namespace greenbody::dem
