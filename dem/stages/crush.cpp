#include "dem/stages/crush.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>
#include <vector>

#include "common/cli.h"
#include "common/errors.h"
#include "common/json.h"
#include "common/law_file.h"
#include "dem/engine/engine.h"
#include "dem/law/law_case.h"
#include "dem/stages/fracture.h"
#include "dem/stages/stage_common.h"

namespace greenbody::dem {

using config::Range;

config::Schema crush_schema() {
  config::Schema s("greenbody-dem crush");
  s.table("crush", "Two rigid platens crush the ejected compact of --from (its law and granules come from there)")
      .string("direction", "axial", "axial: platens on the end faces; diametral: on the curved side (Brazilian "
              "test)", {"axial", "diametral"})
      .real("platen_speed_m_per_s", 0.0125, "m/s", "closing speed of the platen gap (each platen moves at half). "
            "0.0125 m/s is quasi-static: Powder A, N = 300, D = 0.5, run.local_damping = 0.1, paired over 8 "
            "compacts, peak(0.05) / peak(0.025 m/s) = 1.52 +- 0.19 (0.05 m/s is not), and from 0.0125 m/s down "
            "the ratios agree with 1 within the ~12 % pair scatter (README \"Die compaction\", paired ensemble)",
            Range::above(0))
      .real("stop_force_fraction", 0.5, "", "stop once the force, past its peak, is below this fraction of the peak",
            Range{0.0, 1.0, true, true})
      .real("platen_friction", 0.3, "", "Coulomb friction of the platens", Range::at_least(0))
      .real("gap_over_radius", 0.05, "", "initial gap between each platen and the outermost granule / R",
            Range::at_least(0))
      .real("post_peak_strain", 0.05, "", "and only once the platens have closed this fraction of the specimen "
            "size past the peak (a first touching granule is not the peak of the crush)", Range::above(0))
      .integer("seated_contacts", 5, "the crush begins (the peak is tracked) once each platen touches at least this "
               "many granules (a rough end face first meets a few protruding granules)", Range::at_least(1))
      .real("max_strain", 0.3, "", "stop at the latest when the platens have closed this fraction of the specimen "
            "size along the load past its bulk end faces (protruding granules are pushed in first)", Range::above(0));
  s.table("fracture", "Granule fracture: Love-Weber criterion, threshold from the single-granule fracture force "
                      "(README: Particle fracture)")
      .boolean("enabled", true, "granules may fracture")
      .real("force_N", 0.031, "N", "F_0: the fracture force of a granule of reference_radius_m measured in a "
            "single-granule plate test, the platen force at which it breaks (the Weibull scale when "
            "weibull_modulus > 0; Powder A granule tests: 0.024-0.036 N); the DEM turns it into its criterion "
            "value F_eq = F (1 - h/D) with its law's plate curve, so one granule between platens breaks at it",
            Range::above(0))
      .real("reference_radius_m", 50e-6, "m", "R_ref of force_N", Range::above(0))
      .real("size_exponent", 2.0, "", "k in F_f = F_0 (R/R_ref)^k (2: the same strength F/R^2 at every size)",
            Range::between(-10, 10))
      .real("weibull_modulus", 0.0, "", "m of the Weibull-distributed thresholds; 0 = all at F_0 (R/R_ref)^k",
            Range::at_least(0))
      .integer("seed", 1, "seed of the Weibull draws", Range::at_least(0))
      .real("residual_force_fraction", 0.1, "", "a fractured granule's contact forces are capped at this fraction "
            "of its fracture force", Range{0.0, 1.0, false, false})
      .boolean("from_law_file", false, "take the scale, reference size and size exponent (and the Weibull "
               "modulus, see weibull_modulus_from) from /fracture of the compact's contact_law.h5 (law.family = "
               "\"tabulated\"); that scale is already the criterion value F_eq (calibrate evaluated it on the FE "
               "plate stress at the measured fracture approach), used as is instead of force_N")
      .string("weibull_modulus_from", "law_file_if_identifiable", "with from_law_file: where the Weibull modulus "
              "comes from. law_file_if_identifiable: the file's, unless calibrate marked it not identifiable "
              "(/fracture modulus_identifiable = 0: SE/m > 0.3, too few fracture tests), then none (m = 0: every "
              "granule at the scale, a WARNING says so); law_file: the file's even then (opt-in); case: "
              "fracture.weibull_modulus of this case",
              {"law_file_if_identifiable", "law_file", "case"});
  s.table("run", "Time stepping and output")
      .real("time_step_s", 0.0, "s", "dt; 0 = the compact case's rule", Range::at_least(0))
      .real("local_damping", 0.1, "", "Cundall local damping coefficient alpha, 0 = none. Keep it small: its "
            "force alpha |F_net| opposes every granule's motion, and in a crushed (rattling) packing |F_net| "
            "fluctuates far above its mean, so a large alpha drags the slow plastic flow and raises the peak at "
            "a finite speed (Powder A, N = 300, D = 0.5, 0.05 m/s: peak 0.0255 / 0.0299 / 0.0439 / 0.0757 N at "
            "alpha 0.1 / 0.3 / 0.7 / 0.9; quasi-static limit ~0.025 N; README \"Crush\")",
            Range{0.0, 1.0, false, true})
      .real("mass_scaling", 0.0, "", "inertia multiplier of the granules in the crush (0 = the compact's "
            "run.mass_scaling, already in its masses); the automatic time step grows with its square root",
            Range::at_least(0))
      .integer("threads", 1, "OpenMP threads (results are the same for any count)", Range::at_least(1))
      .boolean("adaptive_team", true, stages::adaptive_team_doc)
      .integer("record_every", 100, "a row of the crush curve every this many steps", Range::at_least(1))
      .integer("report_every", 0, "a progress line every this many steps; 0 = every 5000", Range::at_least(0))
      .integer("checkpoint_every", 0, "write state/last.ckpt every this many steps (0: only at the end)",
               Range::at_least(0))
      .integer("vtu_every", 0, "VTU output (particles.pvd, contacts.pvd) every this many steps; 0 = none",
               Range::at_least(0))
      .integer("max_steps", 2000000, "give up after this many steps", Range::at_least(1));
  return s;
}

namespace {

struct Stopped {};

class CrushRun {
 public:
  CrushRun(const config::Case& c, std::filesystem::path compact_dir, const io::OutputDir& out, bool print,
           const RunControl& control)
      : c_(c), compact_dir_(std::move(compact_dir)), out_(out), print_(print), control_(control), vtu_(out.dir()) {}
  CrushResult run(const std::string& command);

 private:
  void set_up();
  void restore();
  void fields(binary::Writer* w, binary::Reader* rd);
  void checkpoint(const std::string& file);
  double force() const {
    const auto& w = engine_->walls();
    return 0.5 * (w[0].compressive_force() + w[1].compressive_force());
  }
  // The force carried through the specimen: the smaller platen load. Before
  // the specimen is seated between both platens one of them may push a
  // loose granule alone; that is no crushing force (quasi-static, both agree).
  // Granules touching platen w (wall contacts carrying a force).
  long platen_contacts(std::size_t w) const {
    const ContactLists& L = engine_->lists();
    long n = 0;
    for (std::size_t i = 0; i < engine_->particles().size(); ++i)
      for (auto q = L.wall_begin(i); q < L.wall_end(i); ++q)
        if (L.wall_of(q) == w) n += engine_->wall_contact_force(i, w).squaredNorm() > 0;
    return n;
  }
  double transmitted_force() const {
    const auto& w = engine_->walls();
    return std::min(w[0].compressive_force(), w[1].compressive_force());
  }
  double displacement() const {
    const auto& w = engine_->walls();
    return w[0].pressing_displacement() + w[1].pressing_displacement();
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void record(bool always = false);

  const config::Case& c_;
  std::filesystem::path compact_dir_;
  const io::OutputDir& out_;
  bool print_;
  RunControl control_;
  stages::VtuSeries vtu_;
  std::optional<config::Case> compact_;
  const config::Case& compact_case() const { return *compact_; }
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<stages::CurveTable> curve_;
  GranuleFracture fracture_;
  CrushResult r_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double stage_work_ = 0, load_length_ = 0, gap_ = 0, previous_wall_time_ = 0;
  long stage_step_ = 0, initial_bond_breaks_ = 0;
  bool seated_ = false;  // both platens touch crush.seated_contacts granules
  std::vector<long> bonded_first_, bonded_second_;  // the bonds intact at the start of the crush
  // Of the bonds intact at the start, how many are not intact now (a bond
  // that broke and was made again by pressing counts as intact).
  long broken_initial_bonds() const {
    long n = 0;
    for (std::size_t b = 0; b < bonded_first_.size(); ++b) {
      const ContactHistory* h = engine_->pair_history(static_cast<std::size_t>(bonded_first_[b]),
                                                      static_cast<std::size_t>(bonded_second_[b]));
      n += h == nullptr || h->bond != BondState::intact;
    }
    return n;
  }
  std::string csv_name_;
  std::string command_;
  stages::LawFileStamp law_stamp_;  // of the compact's law (the crush runs it)
};

void CrushRun::fields(binary::Writer* w, binary::Reader* rd) {
  double wall_time = previous_wall_time_ + elapsed();
  stages::visit_fields(w, rd, r_.particles, r_.loose_granules, r_.specimen_diameter, r_.specimen_height, r_.peak_force,
                       r_.peak_displacement, r_.initial_intact_bonds, initial_bond_breaks_, bonded_first_,
                       bonded_second_, seated_, r_.mass_before, r_.mass_scaling, r_.largest_fracture_load_ratio,
                       stage_work_, load_length_, gap_, r_.protruding_granules, r_.bulk_contact_displacement,
                       stage_step_, wall_time);
  if (rd) previous_wall_time_ = wall_time;
  if (w) {
    vtu_.save(*w);
    fracture_.save(*w);
  } else {
    vtu_.load(*rd);
    fracture_.load(*rd);
  }
}

void CrushRun::checkpoint(const std::string& file) {
  stages::write_checkpoint(out_.path_of("state") / file, {"crush", c_.sha256(), "crush", {}, law_stamp_},
                           [&](binary::Writer* w, binary::Reader* rd) { fields(w, rd); }, *curve_, *engine_);
  curve_->write(out_.path_of(csv_name_));
}

}  // namespace

FractureSettings fracture_settings(const config::Case& c, const config::Case& compact) {
  FractureSettings f;
  f.enabled = c.boolean("fracture.enabled");
  f.force = c.real("fracture.force_N");
  f.reference_radius = c.real("fracture.reference_radius_m");
  f.size_exponent = c.real("fracture.size_exponent");
  f.weibull_modulus = c.real("fracture.weibull_modulus");
  f.seed = static_cast<std::uint64_t>(c.integer("fracture.seed"));
  f.residual_fraction = c.real("fracture.residual_force_fraction");
  if (c.boolean("fracture.from_law_file")) {
    if (compact.string("law.family") != "tabulated")
      throw case_error(c, "fracture.from_law_file", "needs a compact run with law.family = \"tabulated\"");
    const std::filesystem::path file = stages::law_file_path(compact);
    const io::LawFile law = io::read_law_file(file);
    const io::FractureModel& m = law.fracture;
    if (m.criterion != fracture_criterion_name || m.scale_units != "N" || !(m.scale > 0) ||
        !(m.reference_diameter_m > 0))
      throw io::InputError(file.string() + ": /fracture: needs criterion \"" + fracture_criterion_name +
                           "\" (has \"" + m.criterion + "\"), a scale in N (has \"" + m.scale_units +
                           "\") and a reference diameter (write it with greenbody-calibrate law --fractures, or "
                           "set fracture.from_law_file = false and give fracture.force_N)");
    f.force = m.scale;
    f.measure = ThresholdMeasure::equivalent_plate_force;
    f.reference_radius = 0.5 * m.reference_diameter_m;
    f.size_exponent = m.size_exponent;
    // A modulus fitted to a few tests is mostly noise (m = 39 +- 19 from the
    // bundled 3 tests, true 8) and its MLE is biased high, i.e. toward equal
    // thresholds: the scale is used, the modulus only if identifiable or asked for.
    const std::string& from = c.string("fracture.weibull_modulus_from");
    char se[32];
    std::snprintf(se, sizeof se, "%.3g", m.modulus_relative_standard_error);
    if (from == "case") {
      f.weibull_modulus_source = "case (fracture.weibull_modulus_from = \"case\")";
    } else if (m.modulus_identifiable || from == "law_file") {
      f.weibull_modulus = m.weibull_modulus;
      f.weibull_modulus_source = m.modulus_identifiable
                                     ? "law file"
                                     : "law file, not identifiable (SE/m = " + std::string(se) +
                                           "; fracture.weibull_modulus_from = \"law_file\")";
    } else {
      f.weibull_modulus = 0;
      f.weibull_modulus_source = "none: the law file's m = " + io::json_number(m.weibull_modulus) +
                                 " is not identifiable (SE/m = " + se +
                                 " > 0.3); every granule at the scale. Set fracture.weibull_modulus_from = "
                                 "\"case\" and fracture.weibull_modulus, or \"law_file\" to use it anyway";
    }
  }
  return f;
}

namespace {

using stages::BulkFace;
using stages::bulk_end_face;
using stages::largest_cluster;

void CrushRun::set_up() {
  const auto state = compact_dir_ / "state" / "eject.ckpt";
  Engine& e = *engine_;
  const stages::CheckpointHeader h =
      stages::read_checkpoint(state, {"compact", "", "", {}, law_stamp_}, nullptr, nullptr, &e);
  if (print_ && h.law.sha256.empty() && !law_stamp_.sha256.empty())
    std::printf("crush: WARNING: %s records no law file (an older checkpoint): cannot check that %s is the law the "
                "compact was made with\n",
                state.c_str(), law_stamp_.path.c_str());
  if (h.specimen.size() != 2)
    throw io::InputError(state.string() + ": holds no ejected compact (run greenbody-dem compact with all four "
                                          "stages)");
  r_.specimen_height = h.specimen[0];
  r_.specimen_diameter = 2 * h.specimen[1];
  r_.loose_granules = e.drop_particles(largest_cluster(e));
  // Mass scaling of the crush: the compact's masses carry its own
  // run.mass_scaling; rescale inertia (mass and moment alike) to the crush's.
  const double compact_scaling = compact_case().real("run.mass_scaling");
  r_.mass_scaling = c_.real("run.mass_scaling") > 0 ? c_.real("run.mass_scaling") : compact_scaling;
  if (r_.mass_scaling != compact_scaling) {
    Particles& Q = e.particles();
    const double factor = r_.mass_scaling / compact_scaling;
    for (std::size_t i = 0; i < Q.size(); ++i) {
      Q.mass[i] *= factor;
      Q.inverse_mass[i] /= factor;
      Q.inverse_inertia[i] /= factor;
    }
  }
  const Particles& P = e.particles();
  r_.particles = static_cast<long>(P.size());
  double volume = 0;
  Vec3 centre = Vec3::Zero(), lo = P.position[0], hi = P.position[0];
  for (std::size_t i = 0; i < P.size(); ++i) {
    const double v = std::pow(P.radius[i], 3);
    volume += v;
    centre += v * P.position[i];
    lo = lo.cwiseMin(P.position[i] - Vec3::Constant(P.radius[i]));
    hi = hi.cwiseMax(P.position[i] + Vec3::Constant(P.radius[i]));
    r_.mass_before += P.mass[i] / r_.mass_scaling;
  }
  centre /= volume;
  if (print_)
    std::printf("crush: %zu granules, centroid (%.4g, %.4g, %.4g) m, extent x %.4g..%.4g, z %.4g..%.4g m, specimen "
                "H %.4g m, D %.4g m\n",
                P.size(), centre.x(), centre.y(), centre.z(), lo.x(), hi.x(), lo.z(), hi.z(), r_.specimen_height,
                r_.specimen_diameter);
  const double R = compact_case().real("powder.radius_m");
  gap_ = c_.real("crush.gap_over_radius") * R;
  const double mu = c_.real("crush.platen_friction");
  const bool axial = r_.direction == "axial";
  const Vec3 axis = axial ? Vec3::UnitZ() : Vec3::UnitX();
  const int k = axial ? 2 : 0;
  // The platens start a gap from the outermost granules (no granule starts
  // inside a platen), but the specimen's end faces are those of its bulk: a
  // protrusion (a bonded tower left by the ejection, D = 0.55 of the quick
  // example: 3 granules up to 0.19 mm above the top face) is met first and
  // pushed in, and the strain counts from the bulk faces.
  const double band = 0.5 * R;
  const long enough = c_.integer("crush.seated_contacts");
  std::vector<double> below(P.size()), above(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) {
    below[i] = -(P.position[i][k] - P.radius[i]);
    above[i] = P.position[i][k] + P.radius[i];
  }
  const BulkFace first_face = bulk_end_face(below, enough, band), second_face = bulk_end_face(above, enough, band);
  r_.protruding_granules = first_face.protruding + second_face.protruding;
  r_.bulk_contact_displacement = (-first_face.position - lo[k]) + (hi[k] - second_face.position) + 2 * gap_;
  Vec3 first_point = centre, second_point = centre;
  first_point[k] = lo[k] - gap_;
  second_point[k] = hi[k] + gap_;
  if (print_ && r_.protruding_granules > 0)
    std::printf("crush: %ld granules protrude beyond the bulk end faces (by up to %.4g and %.4g m); the platens meet "
                "them first, the strain counts from the bulk faces (platen closure %.4g m)\n",
                r_.protruding_granules, -first_face.position - lo[k], hi[k] - second_face.position,
                r_.bulk_contact_displacement);
  std::vector<Wall> platens{Wall::plane(axial ? "lower_platen" : "first_platen", first_point, axis, mu),
                            Wall::plane(axial ? "upper_platen" : "second_platen", second_point, -axis, mu)};
  const double v = 0.5 * c_.real("crush.platen_speed_m_per_s");
  for (Wall& w : platens) w.velocity = v * w.normal;
  load_length_ = axial ? r_.specimen_height : r_.specimen_diameter;
  e.replace_walls(std::move(platens));
  const double dt = c_.real("run.time_step_s") > 0 ? c_.real("run.time_step_s") : die_time_step(compact_case(), P);
  try {
    e.set_time_step(dt);
  } catch (const std::invalid_argument& error) {
    // crush run.time_step_s = 0: the compact's rule, from its effective case.
    if (c_.real("run.time_step_s") > 0) throw stages::time_step_error(c_, command_, error.what());
    throw stages::time_step_error(compact_case(), "", error.what());
  }
  r_.initial_intact_bonds = e.intact_bonds();
  initial_bond_breaks_ = e.bond_breaks();
  const ContactLists& L = e.lists();
  for (std::size_t i = 0; i < P.size(); ++i)
    for (auto entry = L.pair_begin(i); entry < L.pair_end(i); ++entry)
      if (L.pair_history(entry).bond == BondState::intact) {
        bonded_first_.push_back(static_cast<long>(i));
        bonded_second_.push_back(static_cast<long>(L.partner(entry)));
      }
  try {
    const FractureSettings settings = fracture_settings(c_, compact_case());
    if (print_ && settings.enabled && settings.weibull_modulus_source.rfind("none", 0) == 0)
      std::printf("crush: WARNING: fracture.from_law_file: Weibull modulus %s\n",
                  settings.weibull_modulus_source.c_str());
    fracture_ = GranuleFracture(settings, P.radius, e.law());
  } catch (const std::invalid_argument& error) {
    throw case_error(c_, c_.boolean("fracture.from_law_file") ? "fracture.from_law_file" : "fracture.force_N",
                     error.what());
  }
  record(true);
}

void CrushRun::restore() {
  const auto path = out_.path_of("state") / "last.ckpt";
  fracture_ = GranuleFracture(fracture_settings(c_, compact_case()));  // its thresholds: from the checkpoint
  const stages::FieldVisitor visitor = [&](binary::Writer* w, binary::Reader* rd) { fields(w, rd); };
  stages::read_checkpoint(path, {"crush", c_.sha256(), "", {}, law_stamp_}, visitor, curve_.get(), engine_.get());
  const double dt = c_.real("run.time_step_s") > 0 ? c_.real("run.time_step_s")
                                                    : die_time_step(compact_case(), engine_->particles());
  engine_->set_time_step(dt);
  if (print_)
    std::printf("resume: %s at step %ld (%zu rows kept)\n", path.c_str(), engine_->steps_done(), curve_->rows());
}

void CrushRun::record(bool always) {
  if (!always && stage_step_ % c_.integer("run.record_every") != 0) return;
  const auto& w = engine_->walls();
  const long intact = engine_->intact_bonds();
  const double ke = engine_->particles().translational_energy() + engine_->particles().rotational_energy();
  curve_->add({engine_->time(), displacement(), transmitted_force(), w[0].compressive_force(), w[1].compressive_force(),
               double(broken_initial_bonds()), double(intact), double(engine_->fractured_count()),
               stage_work_ > 0 ? ke / stage_work_ : 0.0},
              "crush");
}

CrushResult CrushRun::run(const std::string& command) {
  r_.direction = c_.string("crush.direction");
  csv_name_ = "crush_" + r_.direction + ".csv";
  const auto compact_file = compact_dir_ / io::effective_case_file;
  if (!std::filesystem::exists(compact_file))
    throw io::InputError(compact_file.string() + ": not found; --from must be the --out of a finished "
                                                      "greenbody-dem compact run");
  cli::CaseOptions options;
  options.case_file = compact_file;
  compact_.emplace(cli::load_case(options, die_compaction_schema()));
  command_ = command;
  law_stamp_ = stages::law_file_stamp(compact_case());
  omp_set_num_threads(static_cast<int>(c_.integer("run.threads")));
  curve_ = std::make_unique<stages::CurveTable>(
      std::vector<std::string>{"time_s", "platen_displacement_m", "force_N", "first_platen_force_N",
                               "second_platen_force_N", "broken_bonds", "intact_bonds", "fractured_granules",
                               "kinetic_to_work"},
      "greenbody-dem crush " + r_.direction + "; platen_displacement_m: closure of the platen gap; forces: "
          "compressive load on the platens > 0, force_N the smaller of the two (carried through the specimen); broken_bonds: "
          "of the bonds intact at the start of the crush, those not intact now; intact_bonds: all intact bonds (pressing "
          "past h_max makes new ones)");
  EngineSettings settings = die_engine_settings(compact_case(), 1e-30, Vec3::Zero());
  settings.adaptive_team = c_.boolean("run.adaptive_team");  // the crush's own threads
  engine_ = std::make_unique<Engine>(make_contact_law(compact_case()), Particles{}, std::vector<Wall>{}, settings);
  if (control_.resume) restore();
  else set_up();
  if (!control_.resume || !std::filesystem::exists(out_.path_of(io::effective_case_file)))
    out_.write_effective_case(c_, command);

  const double stop_fraction = c_.real("crush.stop_force_fraction");
  const double post_peak = c_.real("crush.post_peak_strain") * load_length_;
  const double max_closure = r_.bulk_contact_displacement + c_.real("crush.max_strain") * load_length_;
  const long max_steps = c_.integer("run.max_steps");
  const long seated_contacts = c_.integer("crush.seated_contacts");
  const long report_every = c_.integer("run.report_every") > 0 ? c_.integer("run.report_every") : 5000;
  const long checkpoint_every = c_.integer("run.checkpoint_every"), vtu_every = c_.integer("run.vtu_every");
  const double alpha = c_.real("run.local_damping");
  const double speed = c_.real("crush.platen_speed_m_per_s");
  const long expected = std::lround(max_closure / (speed * engine_->settings().time_step));
  try {
    while (true) {
      Engine& e = *engine_;
      e.step();
      stage_work_ += stages::step_work(e, Vec3::Zero());
      stages::apply_local_damping(e.particles(), alpha, e.settings().time_step);
      ++stage_step_;
      fracture_.check(e);
      r_.largest_fracture_load_ratio = std::max(r_.largest_fracture_load_ratio, fracture_.largest_load_ratio());
      record();
      const double F = transmitted_force(), u = displacement();
      if (!seated_) seated_ = platen_contacts(0) >= seated_contacts && platen_contacts(1) >= seated_contacts;
      if (seated_ && F > r_.peak_force) {
        r_.peak_force = F;
        r_.peak_displacement = u;
      }
      if (print_ && stage_step_ % report_every == 0) {
        std::printf("crush %-9s step %9ld  u %.4e m  F %11.4e N  peak %11.4e N  fractured %ld  ETA %7.1f s\n",
                    r_.direction.c_str(), stage_step_, u, F, r_.peak_force, e.fractured_count(),
                    stages::eta_seconds(elapsed(), stage_step_, expected));
        std::fflush(stdout);
      }
      // Past the peak (the platens have closed their gaps and more) and below
      // the set fraction of it.
      if (r_.peak_force > 0 && u > r_.peak_displacement + post_peak && F < stop_fraction * r_.peak_force)
        break;
      if (u >= max_closure) {
        r_.reached_max_strain = true;
        break;
      }
      if (stage_step_ >= max_steps) throw case_error(c_, "run.max_steps", "reached before the crush ended");
      const long n = e.steps_done();
      if (vtu_every > 0 && stage_step_ % vtu_every == 0) vtu_.write(e, "crush");
      const bool stop = control_.stop_after_steps > 0 && n >= control_.stop_after_steps;
      if ((checkpoint_every > 0 && stage_step_ % checkpoint_every == 0) || stop) checkpoint("last.ckpt");
      if (stop) throw Stopped{};
    }
  } catch (const Stopped&) {
    r_.stopped = true;
    if (print_) std::printf("stopped after step %ld (--stop-after-steps); continue with --resume\n", stage_step_);
    return r_;
  }
  record(true);
  checkpoint("crush.ckpt");
  const Engine& e = *engine_;
  r_.steps = stage_step_;
  r_.final_force = transmitted_force();
  r_.final_displacement = displacement();
  r_.broken_bonds = broken_initial_bonds();
  r_.bond_break_events = e.bond_breaks() - initial_bond_breaks_;
  r_.fractured_granules = e.fractured_count();
  for (const double m : e.particles().mass) r_.mass_after += m / r_.mass_scaling;
  r_.particles_after = static_cast<long>(e.particles().size());
  const double D = r_.specimen_diameter, H = r_.specimen_height;
  // Axial: the peak force over the end face; diametral: the Brazilian tensile
  // strength 2F/(pi D H) (Timoshenko & Goodier; ASTM D3967).
  r_.strength = r_.direction == "axial" ? 4 * r_.peak_force / (M_PI * D * D) : 2 * r_.peak_force / (M_PI * D * H);
  r_.wall_time = previous_wall_time_ + elapsed();

  io::JsonObject summary;
  summary.add("tool", cli::version_string("greenbody-dem crush"))
      .add("direction", r_.direction)
      .add("law_family", e.law().family())
      .add("compact", compact_dir_.string())
      .add("compact_case_sha256", compact_case().sha256())
      .add("seed", static_cast<long>(compact_case().integer("fill.seed")))
      .add("fracture_seed", static_cast<long>(c_.integer("fracture.seed")))
      .add("particles", r_.particles)
      .add("loose_granules_left_out", r_.loose_granules)
      .add("protruding_granules", r_.protruding_granules)
      .add("bulk_contact_platen_displacement_m", r_.bulk_contact_displacement)
      .add("time_step_s", e.settings().time_step)
      .add("steps", r_.steps)
      .add("specimen_diameter_m", D)
      .add("specimen_height_m", H)
      .add("peak_force_N", r_.peak_force)
      .add("peak_platen_displacement_m", r_.peak_displacement)
      .add(r_.direction == "axial" ? "axial_strength_Pa" : "diametral_strength_Pa", r_.strength)
      .add("final_force_N", r_.final_force)
      .add("final_platen_displacement_m", r_.final_displacement)
      .add("stopped_at_max_strain", r_.reached_max_strain)
      .add("initial_intact_bonds", r_.initial_intact_bonds)
      .add("broken_bonds", r_.broken_bonds)
      .add("bond_break_events", r_.bond_break_events)
      .add("fractured_granules", r_.fractured_granules)
      // What the threshold's scale was (README "Particle fracture"): the case's
      // measured plate-test force, or the law file's criterion value.
      .add("fracture_threshold", c_.boolean("fracture.from_law_file") ? "law_file_equivalent_plate_force"
                                                                       : "plate_test_force_N")
      .add("fracture_weibull_modulus", fracture_.settings().weibull_modulus)
      .add("fracture_weibull_modulus_source", fracture_.settings().weibull_modulus_source)
      .add("largest_fracture_load_ratio", r_.largest_fracture_load_ratio)
      .add("mass_scaling", r_.mass_scaling)
      .add("particles_after", r_.particles_after)
      .add("mass_before_kg", r_.mass_before)
      .add("mass_after_kg", r_.mass_after)
      .add("case_sha256", c_.sha256())
      .add("law_file", law_stamp_.path)  // checked against the compact's (state/eject.ckpt)
      .add("law_file_sha256", law_stamp_.sha256)
      .add("wall_time_s", r_.wall_time);
  stages::add_team_summary(summary, e);
  out_.write("summary.json", summary.str());
  return r_;
}

}  // namespace

CrushResult run_crush(const config::Case& c, const std::filesystem::path& compact_dir, const io::OutputDir& out,
                      const std::string& command, bool print_progress, const RunControl& control) {
  stages::PublishedOutputs published(out, {io::effective_case_file, "crush_" + c.string("crush.direction") + ".csv"});
  CrushRun run(c, compact_dir, out, print_progress, control);
  CrushResult r = run.run(command);
  published.keep();
  return r;
}

int run_crush_command(const config::Case& c, const std::filesystem::path& compact_dir, const io::OutputDir& out,
                      const std::string& command, const RunControl& control) {
  const CrushResult r = run_crush(c, compact_dir, out, command, true, control);
  if (r.stopped) return 0;
  std::printf("crush %s: peak %.6g N at %.4g m, strength %.6g Pa, %ld bonds broken, %ld granules fractured -> %s\n",
              r.direction.c_str(), r.peak_force, r.peak_displacement, r.strength, r.broken_bonds,
              r.fractured_granules, out.path_of("crush_" + r.direction + ".csv").c_str());
  return 0;
}

}  // namespace greenbody::dem
