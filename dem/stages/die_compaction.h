#pragma once
// compact: the stages of a die compaction run in order from one case file
// (DESIGN.md, "dem — what it simulates"; issue 6, points 2, 3, 5):
//
//   fill     random overlap-free packing of N granules in the die cavity at the
//            fill density (Powder A's bulk density by default), then settling
//            under gravity with damping until the kinetic energy is small;
//   compact  the upper punch moves down at constant speed until the relative
//            density or the punch pressure reaches its target, then holds until
//            the compact is at rest;
//   unload   the upper punch retracts under force control (speed proportional
//            to its force, capped) until it carries ~0 (spring-back), is held
//            while the compact settles, and is removed;
//   eject    the die wall opens radially under force control until it carries
//            ~0, is held while the compact settles, opens until nothing
//            touches it and is removed; the compact relaxes on the lower punch.
//            A release at a set speed followed by a sudden removal gives the
//            granules following the wall its speed and throws loose ones off
//            (the D = 0.55 quick example had a tower of 3 granules on top).
//
// Checkpoints: DIR/state/<stage>.ckpt at the end of every stage (the state
// from which the next stage, or a crush, starts), DIR/state/last.ckpt every
// run.checkpoint_every steps and at stage ends; --resume continues from
// last.ckpt bit for bit (one thread) and rewrites compaction.csv whole.
//
// Outputs in --out: compaction.csv (one row every run.record_every steps and
// at each stage's ends), summary.json (densities after each stage,
// spring-back, forces at rest, which target stopped the punch and its
// pressure there, seed, N, wall time, case_sha256 = hash of the effective
// configuration, law_file and law_file_sha256 = the tabulated law's bytes,
// also in every checkpoint: a crush --from refuses a law changed since),
// effective_case.toml (a run that fails puts back the earlier one or removes
// it, and the same for compaction.csv: stages::PublishedOutputs); a progress
// line every run.report_every steps (stage, step, density and upper punch
// force, or in the eject the die opening and radial force, then the free
// compact's density; KE/W, in unload and eject KE / released energy; ETA).
//
// Geometry: die axis z through (0, 0); wall 0 = lower punch (plane z = 0,
// fixed), wall 1 = upper punch (plane, normal -z), wall 2 = the die
// (cylinder). Force signs in compaction.csv and summary.json: punch forces
// are compressive-positive (upper_punch_force_N = the push of the powder up on
// the upper punch, lower_punch_force_N = its push down on the lower punch),
// die_wall_force_N = the friction force the die wall carries, positive when it
// holds the powder up (so at rest F_upper + W = F_lower + F_die, W the weight).
// Relative density D = D_part V_solid / V_compact, V_solid = sum (4/3) pi R^3
// (DESIGN.md, generalised to a size distribution).
//
// Quasi-static control: the law's viscous damping (law.restitution), Cundall's
// local non-viscous damping (run.local_damping: each velocity component is
// decelerated by alpha |F| / m, Cundall 1987; PFC's "local damping") and mass
// scaling (run.mass_scaling multiplies the granules' inertia only; D is taken
// from volumes). The ratio of kinetic energy to the external work of the
// stage (punches and gravity) is recorded so a user can see that the run was
// quasi-static.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/atomic_file.h"
#include "common/case_file.h"

namespace greenbody::dem {

config::Schema die_compaction_schema();

// The engine settings of a compact case (skin, friction, bonding, stable-step
// rule); a crush starting from that compact uses the same.
struct EngineSettings;
EngineSettings die_engine_settings(const config::Case& compact_case, double time_step, const Eigen::Vector3d& gravity);
// The automatic time step of a compact case for these granules (run.time_step_s,
// or min(rayleigh_fraction T_R, half the oscillator bound)).
struct Particles;
double die_time_step(const config::Case& compact_case, const Particles& particles);

// What a run found, for the summary and for tests.
struct DieCompactionResult {
  long particles = 0;
  unsigned long seed = 0;
  double time_step = 0;
  // fill
  double fill_density = 0;        // D of the cavity at the fill height
  double settled_bed_density = 0; // D of the settled bed, its height = 2 x mean centre height
  double fill_smallest_gap = 0;   // of the generated packing [m] (>= 0: no overlaps)
  double settled_largest_overlap_over_radius = 0;  // largest h/R after settling
  int fill_sweeps = 0;
  long settle_steps = 0;
  double settle_kinetic_to_work = 0;  // KE / work of gravity when settling stopped
  // compact
  double compact_density = 0;      // D at the end of the punch travel
  double compact_height = 0;       // punch gap at that point [m]
  double max_punch_pressure = 0;   // [Pa]
  double max_kinetic_to_work = 0;  // over the second half of the punch travel
  double compact_kinetic_to_work = 0;  // when the target was reached
  bool compact_stopped_by_pressure = false;  // compact.target_pressure_Pa reached before the density
  double compact_stop_pressure = 0;          // upper punch pressure when the punch stopped [Pa]
  long hold_steps = 0;             // compact stage steps including the hold
  double rest_upper_force = 0, rest_lower_force = 0, rest_die_force = 0, weight = 0;  // [N] after the hold
  std::vector<double> curve_density, curve_pressure;  // upper punch pressure vs D on the way down
  // unload
  double unload_density = 0;
  double spring_back_unload = 0;   // (H_unloaded - H_compact) / H_compact
  // eject
  double eject_density = 0;
  double spring_back_axial = 0;    // (H_ejected - H_compact) / H_compact
  double spring_back_radial = 0;   // (R_ejected - R_die) / R_die
  long compact_intact_bonds = 0, unload_intact_bonds = 0, eject_intact_bonds = 0;  // bonded granule pairs
  long eject_opening_steps = 0;    // steps until the opening die let go of the compact
  // Quasi-static release (unload, eject): kinetic energy at the end of each
  // stage [J], the elastic energy the compact gave back to the retreating
  // wall [J], the settle phase with the wall held, and what the free compact
  // looks like at the end: its largest granule speed, the largest speed over
  // the eject stage, granules standing off its bulk (a tower thrown up by a
  // sudden release).
  double fill_kinetic_energy = 0, compact_kinetic_energy = 0, unload_kinetic_energy = 0, eject_kinetic_energy = 0;
  double unload_released_energy = 0, eject_released_energy = 0;
  long unload_settle_steps = 0, eject_settle_steps = 0;
  double unload_settle_kinetic_to_released = 0, eject_settle_kinetic_to_released = 0;
  double eject_largest_speed = 0;       // at the end [m/s]
  double eject_peak_speed = 0;          // largest over the eject stage [m/s]
  double eject_largest_protrusion = 0;  // beyond the bulk faces [m] (stages::compact_detachment)
  long eject_loose_granules = 0;        // outside the largest cluster
  double wall_time = 0;            // [s]
  bool stopped = false;            // stopped by RunControl::stop_after_steps (checkpoint written)
};

// How a run is driven (command-line flags, not part of the case: they do not
// change the result).
struct RunControl {
  bool resume = false;         // continue from DIR/state/last.ckpt
  long stop_after_steps = 0;   // > 0: write a checkpoint and stop at this step (as if killed)
};

DieCompactionResult run_die_compaction(const config::Case& c, const io::OutputDir& out, const std::string& command,
                                       bool print_progress = true, const RunControl& control = {});
int run_compact(const config::Case& c, const io::OutputDir& out, const std::string& command,
                const RunControl& control = {});

}  // namespace greenbody::dem
