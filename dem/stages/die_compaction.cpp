#include "dem/stages/die_compaction.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/cli.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/json.h"
#include "dem/engine/engine.h"
#include "dem/law/law_case.h"
#include "dem/stages/die_fill.h"
#include "dem/stages/stage_common.h"

namespace greenbody::dem {

using config::Range;

namespace {
// Table 1 of DESIGN.md (Olsson & Larsson 2015), Powder A.
constexpr double powder_A_theoretical_density = 14450.0;  // kg/m^3
constexpr double powder_A_bulk_relative_density = 3.554 / 14.45;
constexpr const char* stage_names[] = {"fill", "compact", "unload", "eject"};
// The settle phase after a force-controlled release (unload, eject): the wall
// is held with Cundall's local damping acting until the kinetic energy is
// small against the elastic energy the release gave back (the work of the
// compact on the retreating wall), so removing the wall then gives the
// granules no momentum.
void add_settle_keys(config::Schema& s, const std::string& held) {
  s.integer("settle_min_steps", 2000, "then " + held + " at least this many steps", Range::at_least(0))
      .integer("settle_max_steps", 20000, "and until settled, at most this many steps", Range::at_least(0))
      .real("settle_kinetic_to_released", 1e-4, "", "settled: kinetic energy below this fraction of the elastic "
            "energy released (work of the compact on the wall in the release)", Range::above(0));
}
}  // namespace

config::Schema die_compaction_schema() {
  config::Schema s("greenbody-dem compact");
  add_law_schema(s);
  s.table("powder", "The granules (DESIGN.md Table 1; defaults: Powder A, granules of 100 um diameter)")
      .real("theoretical_density_kg_per_m3", powder_A_theoretical_density, "kg/m^3",
            "rho_th, density of the fully dense material", Range::above(0))
      .real("particle_relative_density", 0.48, "", "D_part, the granules' own relative density (granule density = "
            "rho_th D_part)", Range{0.0, 1.0, true, false})
      .string("size_distribution", "monodisperse", "granule radii: all equal, log-normal, or a measured table "
              "(size_table)", {"monodisperse", "log_normal", "table"})
      .real("radius_m", 50e-6, "m", "granule radius R (median radius for log_normal; for table the length unit of "
            "run.skin_over_radius only)", Range::above(0))
      .string("size_table", "", "size_distribution = \"table\": CSV diameter_m,cumulative_number_fraction "
              "(fraction by count with a diameter <= d, 0 at the first row, 1 at the last, linear between; relative "
              "to this case file)")
      .real("log_sigma", 0.2, "", "standard deviation of ln R (log_normal)", Range::above(0))
      .real("max_size_ratio", 3.0, "", "R_max/R_min: log_normal radii are truncated to a factor sqrt of it "
            "around the median", Range::above(1))
      .real("friction", 0.58, "", "granule-granule Coulomb friction mu_part", Range::at_least(0));
  s.table("die", "The cylindrical die (axis z) with a flat lower and upper punch")
      .real("radius_m", 3.65e-4, "m", "die radius", Range::above(0))
      .real("fill_height_m", 0.0, "m", "cavity height at fill; 0 = from fill.count and fill.relative_density",
            Range::at_least(0))
      .real("wall_friction", 0.3, "", "Coulomb friction of the die wall", Range::at_least(0))
      .real("punch_friction", 0.3, "", "Coulomb friction of both punches", Range::at_least(0));
  s.table("stages", "Which stages run, in the order fill, compact, unload, eject")
      .string_list("run", {"fill", "compact", "unload", "eject"}, "the stages; a leading part of the sequence",
                   {"fill", "compact", "unload", "eject"});
  s.table("fill", "Random packing in the cavity, then settling under gravity")
      .integer("count", 300, "number of granules N; 0 = as many as die.fill_height_m holds at the fill density",
               Range::at_least(0))
      .real("relative_density", powder_A_bulk_relative_density, "",
            "fill density D_fill = rho_bulk/rho_th (Powder A 3.554/14.45; Powder B 3.382/14.64)",
            Range{0.0, 1.0, true, false})
      .integer("seed", 1, "seed of the random packing (and of log-normal radii)", Range::at_least(0))
      .integer("settle_min_steps", 2000, "settle at least this many steps", Range::at_least(0))
      .integer("settle_max_steps", 50000, "settle at most this many steps", Range::at_least(0))
      .real("settle_kinetic_to_work", 1e-4, "", "settled when the kinetic energy is below this fraction of the "
            "work gravity has done in the settling", Range::above(0));
  s.table("compact", "The upper punch moves down at constant speed to a target")
      .real("punch_speed_m_per_s", 0.2, "m/s", "upper punch speed", Range::above(0))
      .real("target_relative_density", 0.5, "", "stop at this relative density",
            Range{0.0, 1.0, true, false})
      .real("target_pressure_Pa", 0.0, "Pa", "or at this upper punch pressure F/(pi R_die^2), if > 0 and "
            "reached first", Range::at_least(0))
      .integer("hold_min_steps", 2000, "then hold the punch at least this many steps", Range::at_least(0))
      .integer("hold_max_steps", 20000, "and until at rest, at most this many steps", Range::at_least(0))
      .real("rest_kinetic_to_work", 1e-6, "", "at rest: kinetic energy / work of the stage below this",
            Range::above(0));
  s.table("unload", "The upper punch is unloaded under force control to ~0, the compact settles, the punch is "
                    "removed")
      .real("punch_speed_m_per_s", 0.05, "m/s", "largest retraction speed", Range::above(0))
      .real("servo_force_fraction", 0.01, "", "force control: the punch retracts at the largest speed while its "
            "force is above this fraction of the force at rest, proportionally slower below (servo gain = speed / "
            "(fraction x force at rest)), so the compact's top follows it ever more slowly", Range::above(0))
      .real("free_force_fraction", 1e-3, "", "the unloading ends once the punch force is below this fraction of "
            "the force at the end of the hold (spring-back measured there)", Range::at_least(0));
  add_settle_keys(s, "the punch is held");
  s.integer("max_steps", 200000, "give up after this many unloading steps", Range::at_least(1));
  s.table("eject", "The upper punch is removed; the die wall is opened under force control until it carries ~0, the "
                   "compact settles, the die is opened until nothing touches it and is removed; the compact relaxes "
                   "on the lower punch")
      .real("die_opening_speed_m_per_s", 0.05, "m/s", "largest radial opening speed of the die wall", Range::above(0))
      .real("servo_force_fraction", 0.01, "", "force control: the die opens at the largest speed while the radial "
            "force on it is above this fraction of the radial force at the start, proportionally slower below",
            Range::above(0))
      .real("free_force_fraction", 1e-3, "", "the release ends once the radial force is below this fraction of the "
            "radial force at the start", Range::at_least(0));
  add_settle_keys(s, "the die is held");
  s.real("drag_rate_per_s", 2e4, "1/s", "viscous background damping in the eject stage (and the unload settle): "
         "each velocity decays as exp(-rate t). Bonds breaking at the free faces snap granules off at up to "
         "~0.4 m/s (D = 0.55, 200 granules); 2e4/s stops them within R/4, and is far below the compact's "
         "elastic frequencies (~1e6/s), so the spring-back does not see it (README \"Die compaction\")",
         Range::at_least(0));
  s.integer("steps", 20000, "relaxation steps after the die is removed", Range::at_least(0));
  s.table("run", "Time stepping and quasi-static control")
      .real("time_step_s", 0.0, "s", "dt; 0 = min(rayleigh_fraction T_R, half the oscillator bound)",
            Range::at_least(0))
      .real("rayleigh_fraction", 0.2, "", "dt/T_R when dt is chosen automatically", Range::above(0))
      .real("stiffness_approach_over_radius", 0.3, "", "h/R at which the stable step takes the law's stiffness",
            Range::above(0))
      .real("mass_scaling", 1.0, "", "inertia multiplier (quasi-static runs may use > 1)", Range::above(0))
      .real("local_damping", 0.7, "", "Cundall local damping coefficient alpha, 0 = none",
            Range{0.0, 1.0, false, true})
      .real("skin_over_radius", 0.2, "", "Verlet skin / R", Range::above(0))
      .real("gravity_m_per_s2", 9.81, "m/s^2", "gravity along -z", Range::at_least(0))
      .integer("threads", 1, "OpenMP threads (1: bitwise reproducible; results are the same for any count)",
               Range::at_least(1))
      .boolean("adaptive_team", true, stages::adaptive_team_doc)
      .integer("record_every", 100, "a row of compaction.csv every this many steps", Range::at_least(1))
      .integer("report_every", 0, "a progress line every this many steps; 0 = every 5000", Range::at_least(0))
      .integer("checkpoint_every", 0, "also write state/last.ckpt every this many steps (0: only at the end of "
               "each stage, state/<stage>.ckpt); --resume continues from state/last.ckpt", Range::at_least(0))
      .integer("vtu_every", 0, "particles and contacts as VTU (particles.pvd, contacts.pvd) every this many steps; "
               "0 = none", Range::at_least(0));
  return s;
}

EngineSettings die_engine_settings(const config::Case& c, double time_step, const Eigen::Vector3d& gravity) {
  EngineSettings s;
  s.skin = c.real("run.skin_over_radius") * c.real("powder.radius_m");
  s.gravity = gravity;
  s.particle_friction = c.real("powder.friction");
  s.particle_bonding = true;
  s.stiffness_approach_over_radius = c.real("run.stiffness_approach_over_radius");
  s.rayleigh_fraction_limit = std::max(0.3, c.real("run.rayleigh_fraction"));
  s.time_step = time_step;
  s.adaptive_team = c.boolean("run.adaptive_team");
  return s;
}

double die_time_step(const config::Case& c, const Particles& particles) {
  if (c.real("run.time_step_s") > 0) return c.real("run.time_step_s");
  const TimeStepLimits limits =
      time_step_limits(make_contact_law(c), particles, c.real("run.stiffness_approach_over_radius"));
  return std::min(c.real("run.rayleigh_fraction") * limits.rayleigh_time, 0.5 * limits.oscillator_limit);
}

namespace {

enum WallIndex : std::size_t { lower_punch = 0, upper_punch = 1, die_wall = 2 };

// Thrown when --stop-after-steps is reached (after the checkpoint is written).
struct Stopped {};

template <class V>
void visit_result(V&& f, DieCompactionResult& r) {
  f(r.particles, r.seed, r.time_step, r.fill_density, r.settled_bed_density, r.fill_smallest_gap,
    r.settled_largest_overlap_over_radius, r.fill_sweeps, r.settle_steps, r.settle_kinetic_to_work);
  f(r.compact_density, r.compact_height, r.max_punch_pressure, r.max_kinetic_to_work, r.compact_kinetic_to_work,
    r.hold_steps, r.rest_upper_force, r.rest_lower_force, r.rest_die_force, r.weight, r.curve_density,
    r.curve_pressure);
  f(r.unload_density, r.spring_back_unload, r.eject_density, r.spring_back_axial, r.spring_back_radial,
    r.compact_intact_bonds, r.unload_intact_bonds, r.eject_intact_bonds, r.eject_opening_steps, r.wall_time);
  f(r.fill_kinetic_energy, r.compact_kinetic_energy, r.unload_kinetic_energy, r.eject_kinetic_energy,
    r.unload_released_energy, r.eject_released_energy, r.unload_settle_steps, r.eject_settle_steps,
    r.unload_settle_kinetic_to_released, r.eject_settle_kinetic_to_released, r.eject_largest_speed,
    r.eject_peak_speed, r.eject_largest_protrusion, r.eject_loose_granules);
  f(r.compact_stopped_by_pressure, r.compact_stop_pressure);
}

// Everything one stage driver needs; the stages below share it. Every loop
// keeps its state in members, so a checkpoint taken at the end of an
// iteration resumes at the top of the next one.
class DieRun {
 public:
  DieRun(const config::Case& c, const io::OutputDir& out, bool print, const RunControl& control)
      : c_(c), out_(out), print_(print), control_(control), vtu_(out.dir()) {}

  DieCompactionResult run(const std::string& command);

 private:
  void fill();
  void compact();
  void unload();
  void eject();
  // The settle phase of a release (unload, eject: the [table]'s settle keys):
  // loop_ steps with the wall held, done once the kinetic energy is below
  // its fraction of released_, or at the most steps.
  bool settled(const std::string& table) const;
  // Sum over the granules touching the die of the radial force on it [N].
  double radial_die_force() const;

  // One engine step plus local damping and the bookkeeping of work; then
  // the periodic checkpoint and VTU output.
  void step(double drag_rate = 0);
  void after_step(const char* stage);
  void record(const char* stage, bool force = false);
  void progress(const char* stage, long step, long expected_steps);
  void start_stage() {
    stage_work_ = 0;
    stage_step_ = 0;
    phase_ = 0;
    loop_ = 0;
    stage_start_ = std::chrono::steady_clock::now();
    stage_started_ = 1;
  }
  // True once: the stage resumed from a checkpoint skips its set-up.
  bool resuming() {
    const bool r = resuming_;
    resuming_ = false;
    return r;
  }
  EngineSettings engine_settings(double time_step) const;
  void fields(binary::Writer* w, binary::Reader* rd);
  void checkpoint(const std::string& file);
  void restore();

  double relative_density_between_punches() const {
    const auto& w = engine_->walls();
    const double H = w[upper_punch].point.z() - w[lower_punch].point.z();
    return particle_relative_density_ * solid_volume_ / (M_PI * die_radius_ * die_radius_ * H);
  }
  // Solid-volume-weighted means of the centres' height and squared distance
  // from the axis: for a uniformly filled cylinder of height H and radius Rc
  // they are H/2 and Rc^2/2, so they measure a compact's size robustly.
  double mean_height() const {
    const Particles& P = engine_->particles();
    double sum = 0;
    for (std::size_t i = 0; i < P.size(); ++i) sum += std::pow(P.radius[i], 3) * P.position[i].z();
    return sum / cubed_radii_;
  }
  double mean_squared_axis_distance() const {
    const Particles& P = engine_->particles();
    double sum = 0;
    for (std::size_t i = 0; i < P.size(); ++i)
      sum += std::pow(P.radius[i], 3) * (P.position[i].x() * P.position[i].x() + P.position[i].y() * P.position[i].y());
    return sum / cubed_radii_;
  }
  // D of the ejected compact: its height and radius from the statistics
  // above against the same statistics in the die at the end of the hold (so
  // the layering at the walls cancels; the summary's eject_relative_density,
  // also compaction.csv and the progress line once the punch is gone).
  double free_compact_height() const { return r_.compact_height * mean_height() / compact_mean_height_; }
  double free_compact_radius() const {
    return die_radius_ * std::sqrt(mean_squared_axis_distance() / compact_mean_squared_axis_distance_);
  }
  double free_compact_density() const {
    const double H = free_compact_height(), Rc = free_compact_radius();
    return particle_relative_density_ * solid_volume_ / (M_PI * Rc * Rc * H);
  }
  // Gap between the die wall and the outermost granule [m].
  double radial_gap() const {
    const Particles& P = engine_->particles();
    double rim = 0;
    for (std::size_t i = 0; i < P.size(); ++i)
      rim = std::max(rim, std::hypot(P.position[i].x(), P.position[i].y()) + P.radius[i]);
    return engine_->walls()[die_wall].radius - rim;
  }
  double upper_force() const { return engine_->walls()[upper_punch].force.z(); }
  double lower_force() const { return -engine_->walls()[lower_punch].force.z(); }
  double die_force() const { return -engine_->walls()[die_wall].force.z(); }
  double kinetic_energy() const {
    return engine_->particles().translational_energy() + engine_->particles().rotational_energy();
  }
  double kinetic_to_work() const {
    return stage_work_ > 0 ? kinetic_energy() / stage_work_ : 0.0;
  }
  // What shows the run is quasi-static (compaction.csv kinetic_to_work,
  // progress): fill, compact: KE / work of punches and gravity; unload, eject
  // (the compact works on the retreating wall, the stage work is < 0): KE /
  // elastic energy released to the wall, the settle criterion's measure.
  double quasi_static_ratio() const {
    if (stage_index_ < 2) return kinetic_to_work();
    return released_ > 0 ? kinetic_energy() / released_ : 0.0;
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  const config::Case& c_;
  const io::OutputDir& out_;
  bool print_;
  RunControl control_;
  DieCompactionResult r_;
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<stages::CurveTable> curve_;
  stages::VtuSeries vtu_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point stage_start_ = start_;
  double die_radius_ = 0, particle_relative_density_ = 0, solid_volume_ = 0, mean_radius_ = 0, total_mass_ = 0;
  double local_damping_ = 0, cubed_radii_ = 0;
  bool ejected_ = false;
  // Size statistics of the compact at the end of the punch travel (the
  // reference of the spring-back after ejection).
  double compact_mean_height_ = 0, compact_mean_squared_axis_distance_ = 0;
  Vec3 gravity_ = Vec3::Zero();
  double stage_work_ = 0;  // work of the punches and of gravity on the granules in this stage [J]
  long stage_step_ = 0;
  long record_every_ = 1, report_every_ = 0, checkpoint_every_ = 0, vtu_every_ = 0;
  // Loop state of the running stage (see the stages).
  int stage_index_ = 0;      // index into stage_names
  int phase_ = 0;            // compact: 0 travel, 1 hold; eject: 1 once the die is open
  long loop_ = 0;            // iteration counter of the current loop
  double stage_value_ = 0;   // compact: H0; unload, eject: the free force
  double stage_scale_ = 0;   // eject: the radial force on the die at the start
  double released_ = 0;      // unload, eject: elastic energy given back to the retreating wall [J]
  double previous_wall_time_ = 0;  // of the run before a resume
  int stage_started_ = 0;    // 1: the checkpoint is inside the stage (resume skips its set-up)
  bool resuming_ = false;
  std::string command_;      // the command line (names the origin of a key in messages)
  stages::LawFileStamp law_stamp_;  // the law file of this run (checkpoints, summary)
};

void DieRun::fields(binary::Writer* w, binary::Reader* rd) {
  visit_result([&](auto&... x) { stages::visit_fields(w, rd, x...); }, r_);
  stages::visit_fields(w, rd, die_radius_, particle_relative_density_, solid_volume_, mean_radius_, total_mass_,
                       local_damping_, cubed_radii_, ejected_, compact_mean_height_,
                       compact_mean_squared_axis_distance_, gravity_, stage_work_, stage_step_, stage_index_, phase_,
                       loop_, stage_value_, stage_scale_, released_, stage_started_);
  double wall_time = previous_wall_time_ + elapsed();
  stages::visit_fields(w, rd, wall_time);
  if (rd) previous_wall_time_ = wall_time;
  if (w) vtu_.save(*w);
  else vtu_.load(*rd);
}

void DieRun::checkpoint(const std::string& file) {
  std::vector<double> specimen;
  if (ejected_ && r_.eject_density > 0)
    specimen = {r_.compact_height * (1 + r_.spring_back_axial), die_radius_ * (1 + r_.spring_back_radial)};
  stages::write_checkpoint(out_.path_of("state") / file,
                           {"compact", c_.sha256(), stage_names[stage_index_], specimen, law_stamp_},
                           [&](binary::Writer* w, binary::Reader* rd) { fields(w, rd); }, *curve_, *engine_);
  // The curve so far beside it: complete up to this point, rewritten whole later.
  curve_->write(out_.path_of("compaction.csv"));
}

EngineSettings DieRun::engine_settings(double time_step) const {
  return die_engine_settings(c_, time_step, gravity_);
}

void DieRun::restore() {
  const auto path = out_.path_of("state") / "last.ckpt";
  // The engine needs the time step before its state: read the driver fields
  // first (the checkpoint is read once more into the engine).
  stages::read_checkpoint(path, {"compact", c_.sha256(), "", {}, law_stamp_},
                          [&](binary::Writer* w, binary::Reader* rd) { fields(w, rd); }, curve_.get(), nullptr);
  engine_ = std::make_unique<Engine>(make_contact_law(c_), Particles{}, std::vector<Wall>{},
                                     engine_settings(r_.time_step));
  stages::read_checkpoint(path, {"compact", c_.sha256(), "", {}, law_stamp_},
                          [&](binary::Writer* w, binary::Reader* rd) { fields(w, rd); }, curve_.get(), engine_.get());
  resuming_ = stage_started_ != 0;
  if (print_)
    std::printf("resume: %s at step %ld of stage %s (%zu rows of compaction.csv kept)\n", path.c_str(),
                engine_->steps_done(), stage_names[stage_index_], curve_->rows());
}

void DieRun::step(double drag_rate) {
  Engine& e = *engine_;
  const double dt = e.settings().time_step;
  e.step();
  stage_work_ += stages::step_work(e, gravity_);
  stages::apply_local_damping(e.particles(), local_damping_, dt);
  stages::apply_viscous_damping(e.particles(), drag_rate, dt);
  ++stage_step_;
}

void DieRun::after_step(const char* stage) {
  const long n = engine_->steps_done();
  if (vtu_every_ > 0 && n % vtu_every_ == 0) vtu_.write(*engine_, stage);
  const bool stop = control_.stop_after_steps > 0 && n >= control_.stop_after_steps;
  if ((checkpoint_every_ > 0 && n % checkpoint_every_ == 0) || stop) checkpoint("last.ckpt");
  if (stop) throw Stopped{};
}

void DieRun::record(const char* stage, bool force) {
  if (!force && stage_step_ % record_every_ != 0) return;
  const auto& w = engine_->walls();
  const double D = ejected_ ? free_compact_density() : relative_density_between_punches();
  curve_->add({engine_->time(), -w[upper_punch].displacement.z(), D, upper_force(), lower_force(), die_force(),
               quasi_static_ratio()},
              stage);
}

void DieRun::progress(const char* stage, long step, long expected_steps) {
  if (!print_ || report_every_ == 0 || step % report_every_ != 0) return;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start_).count();
  const double eta = stages::eta_seconds(seconds, step, expected_steps);
  if (ejected_) {
    // The upper punch is gone: what the ejection measures is the die's
    // opening and the radial force on it, then (die removed) the free compact.
    if (phase_ < 3)
      std::printf("%-8s step %9ld  die opening %.4e m  F_radial %11.4e N  KE/released %9.2e  ETA %7.1f s\n", stage,
                  step, engine_->walls()[die_wall].radius - die_radius_, radial_die_force(), quasi_static_ratio(),
                  eta);
    else
      std::printf("%-8s step %9ld  die removed, free compact D %.4f  KE/released %9.2e  ETA %7.1f s\n", stage, step,
                  free_compact_density(), quasi_static_ratio(), eta);
  } else {
    std::printf("%-8s step %9ld  D %.4f  F_upper %11.4e N  %s %9.2e  ETA %7.1f s\n", stage, step,
                relative_density_between_punches(), upper_force(), stage_index_ >= 2 ? "KE/released" : "KE/W",
                quasi_static_ratio(), eta);
  }
  std::fflush(stdout);
}

void DieRun::fill() {
  if (!resuming()) {
    const double R = c_.real("powder.radius_m");
    SizeDistribution sizes;
    const std::string& distribution = c_.string("powder.size_distribution");
    sizes.kind = distribution == "log_normal" ? SizeDistribution::Kind::log_normal
                 : distribution == "table"    ? SizeDistribution::Kind::table
                                              : SizeDistribution::Kind::monodisperse;
    if (sizes.kind == SizeDistribution::Kind::table) {
      const std::string& file = c_.string("powder.size_table");
      if (file.empty())
        throw case_error(c_, "powder.size_table", "is empty; size_distribution = \"table\" needs the CSV "
                                                  "diameter_m,cumulative_number_fraction to read");
      sizes.table = read_size_table(config::resolve_relative_to(c_.source(), file));
    }
    sizes.radius = R;
    sizes.log_sigma = c_.real("powder.log_sigma");
    sizes.max_size_ratio = c_.real("powder.max_size_ratio");
    die_radius_ = c_.real("die.radius_m");
    particle_relative_density_ = c_.real("powder.particle_relative_density");
    const double D_fill = c_.real("fill.relative_density");
    if (D_fill >= particle_relative_density_)
      throw case_error(c_, "fill.relative_density", "must be below powder.particle_relative_density (a fill packs "
                                                    "whole granules)");
    r_.seed = static_cast<unsigned long>(c_.integer("fill.seed"));

    // N from the fill height or the fill height from N: D_fill = D_part V_solid / (pi R_die^2 H).
    long count = c_.integer("fill.count");
    double H = c_.real("die.fill_height_m");
    if ((count > 0) == (H > 0))
      throw case_error(c_, "fill.count", "give exactly one of fill.count and die.fill_height_m (the other is 0)");
    std::vector<double> radii;
    if (count == 0) {
      // Mean granule volume of the distribution, from a large sample of it.
      const auto sample = draw_radii(sizes, 10000, r_.seed);
      const double v_mean = solid_volume(sample) / 10000.0;
      count = std::lround(D_fill / particle_relative_density_ * M_PI * die_radius_ * die_radius_ * H / v_mean);
      if (count < 1) throw case_error(c_, "die.fill_height_m", "holds no granule at the fill density");
    }
    radii = draw_radii(sizes, static_cast<std::size_t>(count), r_.seed);
    solid_volume_ = solid_volume(radii);
    // The cavity height that gives exactly D_fill for these granules.
    H = particle_relative_density_ * solid_volume_ / (D_fill * M_PI * die_radius_ * die_radius_);
    const DieCavity cavity{die_radius_, 0.0, H};
    const double r_max = radii.empty() ? 0.0 : *std::max_element(radii.begin(), radii.end());
    if (die_radius_ <= r_max)
      throw case_error(c_, "die.radius_m", "is not larger than the largest granule (radius " + std::to_string(r_max) +
                                               " m): the die cannot hold one");
    RandomPacking packing;
    try {
      packing = pack_randomly(radii, cavity, r_.seed);
    } catch (const std::runtime_error& e) {
      throw case_error(c_, "fill.relative_density", e.what());
    }
    r_.fill_sweeps = packing.sweeps;
    r_.fill_smallest_gap = packing.smallest_gap;
    r_.particles = count;
    r_.fill_density = particle_relative_density_ * solid_volume_ / cavity.volume();

    // The engine: granule density rho_th D_part, times the mass scaling (inertia only).
    const double density = c_.real("powder.theoretical_density_kg_per_m3") * particle_relative_density_ *
                           c_.real("run.mass_scaling");
    Particles particles;
    for (std::size_t i = 0; i < radii.size(); ++i) particles.add(packing.centres[i], radii[i], density);
    mean_radius_ = 0;
    for (const double r : radii) mean_radius_ += r / double(radii.size());
    cubed_radii_ = 0;
    for (const double r : radii) cubed_radii_ += r * r * r;
    total_mass_ = 0;
    for (const double m : particles.mass) total_mass_ += m;

    const double mu_punch = c_.real("die.punch_friction");
    std::vector<Wall> walls{Wall::plane("lower_punch", Vec3::Zero(), Vec3::UnitZ(), mu_punch),
                            Wall::plane("upper_punch", Vec3(0, 0, H), -Vec3::UnitZ(), mu_punch),
                            Wall::die("die", Vec3::Zero(), die_radius_, c_.real("die.wall_friction"))};
    const ContactLaw law = make_contact_law(c_);
    // Mass scaling must not make the powder heavier: gravity is divided by it,
    // so the weight the punches carry is the physical one.
    gravity_ = Vec3(0, 0, -c_.real("run.gravity_m_per_s2") / c_.real("run.mass_scaling"));
    const double dt = die_time_step(c_, particles);
    r_.time_step = dt;
    local_damping_ = c_.real("run.local_damping");
    engine_ = std::make_unique<Engine>(law, std::move(particles), std::move(walls), engine_settings(dt));
    try {
      engine_->setup();
    } catch (const std::invalid_argument& e) {
      throw stages::time_step_error(c_, command_, e.what());
    }
    r_.weight = total_mass_ * gravity_.norm();
    // Settle under gravity with the upper punch at the fill height (the cavity
    // is struck off level with the die top, as in a die fill).
    start_stage();
    record("fill", true);
  }
  const long min_steps = c_.integer("fill.settle_min_steps"), max_steps = c_.integer("fill.settle_max_steps");
  const double settled = c_.real("fill.settle_kinetic_to_work");
  while (stage_step_ < max_steps) {
    step();
    record("fill");
    progress("fill", stage_step_, max_steps);
    if (stage_step_ >= min_steps && kinetic_to_work() < settled) break;
    after_step("fill");
  }
  record("fill", true);
  const Particles& P = engine_->particles();
  double overlap = 0;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (std::size_t j = i + 1; j < P.size(); ++j)
      overlap = std::max(overlap, (P.radius[i] + P.radius[j] - (P.position[i] - P.position[j]).norm()) /
                                      std::min(P.radius[i], P.radius[j]));
  r_.settled_largest_overlap_over_radius = std::max(0.0, overlap);
  // The bed's height as twice the solid-volume-weighted mean height of the
  // centres (exact for a uniformly filled column, and unlike the highest
  // granule not set by one loose granule on top).
  r_.settled_bed_density =
      particle_relative_density_ * solid_volume_ / (M_PI * die_radius_ * die_radius_ * 2 * mean_height());
  r_.settle_kinetic_to_work = kinetic_to_work();
  r_.fill_kinetic_energy = kinetic_energy();
  r_.settle_steps = stage_step_;
  if (print_)
    std::printf("fill: N = %ld, seed %lu, D_fill %.4f (packed in %d sweeps, smallest gap %.3g m), settled in %ld "
                "steps (KE/W = %.2e): bed D %.4f, largest overlap h/R %.2e\n",
                r_.particles, r_.seed, r_.fill_density, r_.fill_sweeps, r_.fill_smallest_gap, stage_step_,
                r_.settle_kinetic_to_work, r_.settled_bed_density, r_.settled_largest_overlap_over_radius);
}

void DieRun::compact() {
  Wall& punch = engine_->walls()[upper_punch];
  const double v = c_.real("compact.punch_speed_m_per_s");
  const double D_target = c_.real("compact.target_relative_density");
  const double P_target = c_.real("compact.target_pressure_Pa");
  const double area = M_PI * die_radius_ * die_radius_;
  if (!resuming()) {
    if (D_target <= relative_density_between_punches())
      throw case_error(c_, "compact.target_relative_density", "is not above the fill density");
    start_stage();
    stage_value_ = punch.point.z();  // H0
    punch.velocity = Vec3(0, 0, -v);
  }
  const double H0 = stage_value_;
  const double H_target = particle_relative_density_ * solid_volume_ / (D_target * area);
  const long expected = std::lround((H0 - H_target) / (v * engine_->settings().time_step));
  while (phase_ == 0) {
    step();
    record("compact");
    progress("compact", stage_step_, expected);
    const double pressure = upper_force() / area, D = relative_density_between_punches();
    r_.max_punch_pressure = std::max(r_.max_punch_pressure, pressure);
    // KE/W over the second half of the punch travel, where the punch works on
    // the powder (early on, W is small and the ratio says little).
    if (2 * (H0 - punch.point.z()) > H0 - H_target)
      r_.max_kinetic_to_work = std::max(r_.max_kinetic_to_work, kinetic_to_work());
    if (stage_step_ % 10 == 0) {
      r_.curve_density.push_back(D);
      r_.curve_pressure.push_back(pressure);
    }
    if (D >= D_target || (P_target > 0 && pressure >= P_target)) {
      punch.velocity.setZero();
      r_.compact_stopped_by_pressure = D < D_target;
      r_.compact_stop_pressure = pressure;
      r_.compact_density = relative_density_between_punches();
      r_.compact_height = punch.point.z() - engine_->walls()[lower_punch].point.z();
      r_.compact_kinetic_to_work = kinetic_to_work();
      record("compact", true);
      phase_ = 1;
      loop_ = 0;
    } else if (stage_step_ > 100 * expected + 1000) {
      throw case_error(c_, "compact.target_relative_density", "not reached (the punch went past its expected travel)");
    }
    after_step("compact");
  }
  // Hold until at rest, so the forces on the walls balance the weight.
  const long hold_min = c_.integer("compact.hold_min_steps"), hold_max = c_.integer("compact.hold_max_steps");
  const double rest = c_.real("compact.rest_kinetic_to_work");
  for (; loop_ < std::max(hold_min, hold_max); ++loop_) {
    step();
    record("compact");
    if (loop_ + 1 >= hold_min && kinetic_to_work() < rest) break;
    if (loop_ + 1 < std::max(hold_min, hold_max)) {
      ++loop_;  // the checkpoint must see the next iteration's counter
      after_step("compact");
      --loop_;
    }
  }
  r_.hold_steps = stage_step_;
  r_.compact_intact_bonds = engine_->intact_bonds();
  record("compact", true);
  r_.rest_upper_force = upper_force();
  r_.rest_lower_force = lower_force();
  r_.rest_die_force = die_force();
  r_.compact_kinetic_energy = kinetic_energy();
  compact_mean_height_ = mean_height();
  compact_mean_squared_axis_distance_ = mean_squared_axis_distance();
  if (print_)
    std::printf("compact: D %.4f at punch gap %.6g m, max pressure %.6g Pa, max KE/W %.3g; at rest F_upper %.6g N, "
                "F_lower %.6g N, F_die %.6g N, weight %.3g N, %ld intact bonds\n",
                r_.compact_density, r_.compact_height, r_.max_punch_pressure, r_.max_kinetic_to_work,
                r_.rest_upper_force, r_.rest_lower_force, r_.rest_die_force, r_.weight, r_.compact_intact_bonds);
}

bool DieRun::settled(const std::string& table) const {
  const long min_steps = c_.integer(table + ".settle_min_steps");
  const long max_steps = std::max(min_steps, c_.integer(table + ".settle_max_steps"));
  return loop_ >= max_steps ||
         (loop_ >= min_steps && kinetic_energy() < c_.real(table + ".settle_kinetic_to_released") * released_);
}

void DieRun::unload() {
  // Force control toward zero load (the servo of walls.h): the punch retracts
  // at a speed proportional to its force, capped, so the compact's top, which
  // follows it, slows down with it; then the punch is held while the compact
  // settles under local damping. A retraction at constant speed stopped at
  // ~0 force and the punch then removed left the top granules moving up at
  // the punch speed: bonds broke and a tower of 3 granules was thrown up
  // (D = 0.55, quick example).
  Wall& punch = engine_->walls()[upper_punch];
  const long max_steps = c_.integer("unload.max_steps");
  const double v = c_.real("unload.punch_speed_m_per_s");
  const double drag = c_.real("eject.drag_rate_per_s");  // in the settle: the compact is as free as in the eject
  if (!resuming()) {
    start_stage();
    released_ = 0;
    const double F0 = std::max(upper_force(), 0.0);
    stage_value_ = c_.real("unload.free_force_fraction") * F0;
    if (F0 > 0) punch.set_force_control(0.0, v / (c_.real("unload.servo_force_fraction") * F0), v);
  }
  const double free_force = stage_value_;
  while (true) {
    if (phase_ == 0 && upper_force() <= free_force) {
      punch.control = Wall::Control::velocity;
      punch.velocity.setZero();
      record("unload", true);
      const double H = punch.point.z() - engine_->walls()[lower_punch].point.z();
      r_.unload_density = relative_density_between_punches();
      r_.spring_back_unload = (H - r_.compact_height) / r_.compact_height;
      phase_ = 1;
      loop_ = 0;
    }
    if (phase_ == 1 && settled("unload")) break;
    if (phase_ == 0 && stage_step_ >= max_steps)
      throw case_error(c_, "unload.max_steps", "reached before the punch force fell to 0");
    step(phase_ == 1 ? drag : 0.0);
    // The elastic energy the compact gives back: its work on the punch.
    released_ += engine_->settings().time_step * upper_force() * punch.velocity.z();
    if (phase_ == 1) ++loop_;
    record("unload");
    progress("unload", stage_step_, max_steps);
    after_step("unload");
  }
  record("unload", true);
  r_.unload_released_energy = released_;
  r_.unload_settle_steps = loop_;
  r_.unload_kinetic_energy = kinetic_energy();
  r_.unload_settle_kinetic_to_released = released_ > 0 ? r_.unload_kinetic_energy / released_ : 0.0;
  r_.unload_intact_bonds = engine_->intact_bonds();
  if (print_)
    std::printf("unload: free at punch gap %.6g m after %ld steps: spring-back %.4f %%, D %.4f; settled %ld steps "
                "(KE %.3g J = %.2e of the %.3g J released), %ld intact bonds\n",
                r_.compact_height * (1 + r_.spring_back_unload), stage_step_ - loop_, 100 * r_.spring_back_unload,
                r_.unload_density, loop_, r_.unload_kinetic_energy, r_.unload_settle_kinetic_to_released, released_,
                r_.unload_intact_bonds);
}

double DieRun::radial_die_force() const {
  const Particles& P = engine_->particles();
  const ContactLists& L = engine_->lists();
  double F = 0;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (auto q = L.wall_begin(i); q < L.wall_end(i); ++q)
      if (L.wall_of(q) == die_wall) {
        const Vec3 f = engine_->wall_contact_force(i, die_wall);
        const double rho = std::hypot(P.position[i].x(), P.position[i].y());
        if (rho > 0) F += std::abs(f.x() * P.position[i].x() + f.y() * P.position[i].y()) / rho;
      }
  return F;
}

void DieRun::eject() {
  // The upper punch (carrying ~0 after the unload) is taken away. The die
  // wall then opens under force control (radial speed proportional to the
  // radial force on it, capped) until it carries ~0, is held while the
  // compact settles, opens slowly until no granule touches it and is
  // removed: the radial stress (tens of MPa against bonds of ~1 MPa) is
  // released without a shock, as in a die ejection (the compact pushed out
  // gradually), and removing a wall that carries nothing gives no granule a
  // velocity.
  auto& walls = engine_->walls();
  const double v = c_.real("eject.die_opening_speed_m_per_s"), servo = c_.real("eject.servo_force_fraction");
  const double drag = c_.real("eject.drag_rate_per_s");
  if (!resuming()) {
    walls[upper_punch].point.z() += 1e3 * die_radius_;
    ejected_ = true;
    start_stage();
    released_ = 0;
    stage_scale_ = radial_die_force();
    stage_value_ = c_.real("eject.free_force_fraction") * stage_scale_;
  }
  const double gain = stage_scale_ > 0 ? v / (servo * stage_scale_) : 0.0;
  const double dt = engine_->settings().time_step;
  const long steps = c_.integer("eject.steps");
  const long limit = 100 * (steps + c_.integer("eject.settle_max_steps")) + 1000000;
  while (true) {
    const double radial = radial_die_force();
    if (phase_ == 0 && radial <= stage_value_) {
      phase_ = 1;
      loop_ = 0;
    }
    if (phase_ == 1 && settled("eject")) {
      r_.eject_settle_steps = loop_;
      r_.eject_settle_kinetic_to_released = released_ > 0 ? kinetic_energy() / released_ : 0.0;
      phase_ = 2;
      loop_ = 0;
    }
    if (phase_ == 2 && radial == 0 && die_force() == 0) {
      walls[die_wall].radius *= 1e3;
      r_.eject_opening_steps = stage_step_;
      phase_ = 3;
      loop_ = 0;
    }
    if (phase_ == 3 && loop_ >= steps) break;
    if (stage_step_ > limit) throw case_error(c_, "eject.die_opening_speed_m_per_s", "the die never came free");
    // Phase 2: the last contacts let go at the servo's slow end speed.
    const double rate = phase_ == 0 ? std::min(v, gain * radial) : phase_ == 2 ? servo * v : 0.0;
    walls[die_wall].radius += rate * dt;
    released_ += radial * rate * dt;
    step(drag);
    if (phase_ == 1 || phase_ == 3) ++loop_;
    r_.eject_peak_speed = std::max(r_.eject_peak_speed, stages::largest_speed(engine_->particles()));
    record("eject");
    progress("eject", stage_step_, steps);
    after_step("eject");
  }
  record("eject", true);
  // Spring-back from the size statistics of the granules' centres, against
  // the same statistics in the die at the end of the hold (so the layering
  // at the walls cancels).
  const double top = free_compact_height(), rim = free_compact_radius();
  r_.spring_back_axial = top / r_.compact_height - 1;
  r_.spring_back_radial = rim / die_radius_ - 1;
  r_.eject_density = free_compact_density();
  r_.eject_intact_bonds = engine_->intact_bonds();
  r_.eject_released_energy = released_;
  r_.eject_kinetic_energy = kinetic_energy();
  r_.eject_largest_speed = stages::largest_speed(engine_->particles());
  // The bulk faces as the crush finds them (5 granules within R/2).
  const stages::Detachment off = stages::compact_detachment(*engine_, 5, 0.5 * mean_radius_);
  r_.eject_largest_protrusion = off.largest_protrusion;
  r_.eject_loose_granules = off.loose;
  if (print_)
    std::printf("eject: height %.6g m, radius %.6g m: axial spring-back %.4f %%, radial %.4f %%, D %.4f, %ld intact "
                "bonds; die free after %ld steps (settled %ld steps, KE/released %.2e); at the end KE %.3g J, largest "
                "speed %.3g m/s (over the stage %.3g m/s), largest protrusion %.3g R, %ld loose granules\n",
                top, rim, 100 * r_.spring_back_axial, 100 * r_.spring_back_radial, r_.eject_density,
                r_.eject_intact_bonds, r_.eject_opening_steps, r_.eject_settle_steps,
                r_.eject_settle_kinetic_to_released, r_.eject_kinetic_energy, r_.eject_largest_speed,
                r_.eject_peak_speed, r_.eject_largest_protrusion / mean_radius_, r_.eject_loose_granules);
}

DieCompactionResult DieRun::run(const std::string& command) {
  const auto& stages = c_.string_list("stages.run");
  for (std::size_t k = 0; k < stages.size(); ++k)
    if (stages[k] != stage_names[k])
      throw case_error(c_, "stages.run", "must be a leading part of [\"fill\", \"compact\", \"unload\", \"eject\"] "
                                         "(each stage starts from the previous one)");
  if (stages.empty()) throw case_error(c_, "stages.run", "is empty");
  omp_set_num_threads(static_cast<int>(c_.integer("run.threads")));
  command_ = command;
  law_stamp_ = stages::law_file_stamp(c_);
  record_every_ = c_.integer("run.record_every");
  report_every_ = c_.integer("run.report_every");
  if (report_every_ == 0) report_every_ = 5000;
  checkpoint_every_ = c_.integer("run.checkpoint_every");
  vtu_every_ = c_.integer("run.vtu_every");
  curve_ = std::make_unique<stages::CurveTable>(
      std::vector<std::string>{"time_s", "punch_displacement_m", "relative_density", "upper_punch_force_N",
                               "lower_punch_force_N", "die_wall_force_N", "kinetic_to_work"},
      "greenbody-dem compact, law.family = " + c_.string("law.family") +
          "; punch_displacement_m: upper punch travel, down > 0; punch forces compressive > 0; "
          "die_wall_force_N: friction the die carries, > 0 holding the powder up; kinetic_to_work: kinetic "
          "energy / work of the punches and gravity in the stage (fill, compact), / elastic energy released to the "
          "retreating punch or die (unload, eject); relative_density: between the punches, after the upper punch is "
          "removed (eject) of the free compact");
  // A resumed run keeps the effective case of the run it continues.
  if (control_.resume) restore();
  if (!control_.resume || !std::filesystem::exists(out_.path_of(io::effective_case_file)))
    out_.write_effective_case(c_, command);
  const int first = stage_index_;
  try {
    for (int k = first; k < static_cast<int>(stages.size()); ++k) {
      stage_index_ = k;
      if (k == 0) fill();
      if (k == 1) compact();
      if (k == 2) unload();
      if (k == 3) eject();
      // The state at the end of every stage (a crush starts from eject.ckpt).
      // Written before the next stage starts: it resumes at that stage's top.
      stage_started_ = 0;
      if (k + 1 < static_cast<int>(stages.size())) {
        stage_index_ = k + 1;
        checkpoint(std::string(stage_names[k]) + ".ckpt");
        checkpoint("last.ckpt");
      } else {
        checkpoint(std::string(stage_names[k]) + ".ckpt");
      }
    }
  } catch (const Stopped&) {
    r_.stopped = true;
    r_.wall_time = previous_wall_time_ + elapsed();
    if (print_)
      std::printf("stopped after step %ld (--stop-after-steps); continue with --resume\n", engine_->steps_done());
    return r_;
  }
  curve_->write(out_.path_of("compaction.csv"));
  r_.wall_time = previous_wall_time_ + elapsed();

  io::JsonObject summary;
  summary.add("tool", cli::version_string("greenbody-dem compact"))
      .add("law_family", engine_->law().family())
      .add("seed", static_cast<long>(r_.seed))
      .add("particles", r_.particles)
      .add("time_step_s", r_.time_step)
      .add("steps", engine_->steps_done())
      .add("fill_relative_density", r_.fill_density)
      .add("settled_bed_relative_density", r_.settled_bed_density)
      .add("fill_smallest_gap_m", r_.fill_smallest_gap)
      .add("settled_largest_overlap_over_radius", r_.settled_largest_overlap_over_radius)
      .add("settle_steps", r_.settle_steps)
      .add("settle_kinetic_to_work", r_.settle_kinetic_to_work)
      .add("fill_kinetic_energy_J", r_.fill_kinetic_energy)
      .add("fill_packing_sweeps", static_cast<long>(r_.fill_sweeps));
  if (stages.size() > 1)
    summary.add("compact_relative_density", r_.compact_density)
        .add("compact_height_m", r_.compact_height)
        .add("max_punch_pressure_Pa", r_.max_punch_pressure)
        .add("max_kinetic_to_work", r_.max_kinetic_to_work)
        .add("kinetic_to_work_at_target", r_.compact_kinetic_to_work)
        .add("rest_upper_punch_force_N", r_.rest_upper_force)
        .add("rest_lower_punch_force_N", r_.rest_lower_force)
        .add("rest_die_wall_force_N", r_.rest_die_force)
        .add("weight_N", r_.weight)
        .add("compact_steps_with_hold", r_.hold_steps)
        .add("compact_intact_bonds", r_.compact_intact_bonds)
        .add("compact_kinetic_energy_J", r_.compact_kinetic_energy);
  if (stages.size() > 2)
    summary.add("unload_relative_density", r_.unload_density).add("spring_back_unload", r_.spring_back_unload)
        .add("unload_intact_bonds", r_.unload_intact_bonds)
        .add("unload_released_energy_J", r_.unload_released_energy)
        .add("unload_settle_steps", r_.unload_settle_steps)
        .add("unload_settle_kinetic_to_released", r_.unload_settle_kinetic_to_released)
        .add("unload_kinetic_energy_J", r_.unload_kinetic_energy);
  if (stages.size() > 3)
    summary.add("eject_relative_density", r_.eject_density)
        .add("spring_back_axial", r_.spring_back_axial)
        .add("spring_back_radial", r_.spring_back_radial)
        .add("eject_die_opening_steps", r_.eject_opening_steps)
        .add("eject_intact_bonds", r_.eject_intact_bonds)
        .add("eject_compact_height_m", r_.compact_height * (1 + r_.spring_back_axial))
        .add("eject_compact_radius_m", die_radius_ * (1 + r_.spring_back_radial))
        .add("eject_released_energy_J", r_.eject_released_energy)
        .add("eject_settle_steps", r_.eject_settle_steps)
        .add("eject_settle_kinetic_to_released", r_.eject_settle_kinetic_to_released)
        .add("eject_kinetic_energy_J", r_.eject_kinetic_energy)
        .add("eject_largest_speed_m_per_s", r_.eject_largest_speed)
        .add("eject_stage_largest_speed_m_per_s", r_.eject_peak_speed)
        .add("eject_largest_protrusion_m", r_.eject_largest_protrusion)
        .add("eject_loose_granules", r_.eject_loose_granules);
  summary.add("bond_breaks", engine_->bond_breaks());
  if (stages.size() > 1)  // which target ended the punch travel, and the pressure there
    summary.add("compact_stopped_by", r_.compact_stopped_by_pressure ? "target_pressure" : "target_relative_density")
        .add("compact_target_pressure_Pa", c_.real("compact.target_pressure_Pa"))
        .add("compact_punch_pressure_at_stop_Pa", r_.compact_stop_pressure);
  stages::add_team_summary(summary, *engine_);
  summary.add("case_sha256", c_.sha256()).add("wall_time_s", r_.wall_time);
  // The law the compact was made with (a crush --from checks it again).
  summary.add("law_file", law_stamp_.path).add("law_file_sha256", law_stamp_.sha256);
  out_.write("summary.json", summary.str());
  return r_;
}

}  // namespace

DieCompactionResult run_die_compaction(const config::Case& c, const io::OutputDir& out, const std::string& command,
                                       bool print_progress, const RunControl& control) {
  stages::PublishedOutputs published(out, {io::effective_case_file, "compaction.csv"});
  DieRun run(c, out, print_progress, control);
  DieCompactionResult r = run.run(command);
  published.keep();
  return r;
}

int run_compact(const config::Case& c, const io::OutputDir& out, const std::string& command,
                const RunControl& control) {
  const DieCompactionResult r = run_die_compaction(c, out, command, true, control);
  if (r.stopped) return 0;
  std::printf("compact: wrote %s, %s, %s, %s\n", out.path_of("compaction.csv").c_str(),
              out.path_of("summary.json").c_str(), out.path_of(io::effective_case_file).c_str(),
              (out.path_of("state") / "<stage>.ckpt").c_str());
  return 0;
}

}  // namespace greenbody::dem
