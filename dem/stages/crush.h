#pragma once
// crush: a saved compact crushed between two rigid platens (issue 6, point 3):
//
//   greenbody-dem crush CASE --from COMPACT_DIR --out DIR [--resume]
//
// loads COMPACT_DIR/state/eject.ckpt (the ejected compact of `greenbody-dem
// compact`, with every contact history; its law and granule settings come from
// COMPACT_DIR/effective_case.toml, so one compaction serves both directions)
// and places two flat platens a small gap from its outermost granules:
//   axial      on the end faces (normals +-z), the compression test;
//   diametral  on the curved side (normals +-x), the Brazilian test.
// Both platens move toward each other at half the platen speed each (velocity
// control); the run stops once the platen force, past its peak, has fallen
// below crush.stop_force_fraction x peak (or the platens have closed
// crush.max_strain of the specimen past its bulk end faces: granules protruding
// beyond those, e.g. a bonded tower left by the ejection, are pushed in first). Gravity is off in the crush: the
// compact's weight (~1e-6 N) is far below the crushing forces, and the
// Brazilian specimen then needs no support.
//
// The law: the compact's (its effective case's law.file); a law file whose
// bytes differ from those recorded in eject.ckpt is refused (InputError naming
// both files and hashes), the compact's contact histories belong to its law.
//
// The specimen is the largest cluster of touching or bonded granules; granules
// that came loose in the ejection are left out (counted in the summary).
// Particle fracture (dem/stages/fracture.h) is checked after every step.
//
// Outputs: crush_axial.csv or crush_diametral.csv (time_s,
// platen_displacement_m = closure of the platen gap, force_N = the smaller of the
// two platens' compressive loads, first/second_platen_force_N, broken_bonds =
// of the bonds intact at the start, those not intact now, intact_bonds,
// fractured_granules, kinetic_to_work, stage), summary.json (peak force and its
// displacement, axial strength 4F/(pi D^2) or diametral strength 2F/(pi D H),
// D, H of the specimen, counts, seed, wall time, case sha256, law file and
// its sha256, the Weibull modulus used and where it came from),
// effective_case.toml, state/crush.ckpt (and state/last.ckpt every
// run.checkpoint_every steps; --resume continues from it), VTU series every
// run.vtu_every steps. Progress line: stage, step, displacement, force, ETA.
#include <string>

#include "common/atomic_file.h"
#include "common/case_file.h"
#include "dem/stages/die_compaction.h"

namespace greenbody::dem {

config::Schema crush_schema();

struct FractureSettings;
// [fracture] of a crush case; with fracture.from_law_file, the threshold
// distribution from /fracture of the compact's tabulated contact_law.h5.
FractureSettings fracture_settings(const config::Case& crush_case, const config::Case& compact_case);

struct CrushResult {
  std::string direction;
  long particles = 0, steps = 0;
  long loose_granules = 0;  // not in the largest cluster of the ejected compact: left out of the crush
  // Granules standing out beyond the bulk end faces (a bonded tower, a loose
  // surface granule): the platens meet them first and push them in.
  long protruding_granules = 0;
  // Platen closure at which both platens reach the bulk end faces: the
  // specimen's strain (crush.max_strain) counts from here.
  double bulk_contact_displacement = 0;  // [m]
  double specimen_diameter = 0, specimen_height = 0;  // [m]
  double peak_force = 0, peak_displacement = 0;       // [N], [m]
  double strength = 0;                                // [Pa]
  double final_force = 0, final_displacement = 0;
  long initial_intact_bonds = 0, broken_bonds = 0, fractured_granules = 0;
  long bond_break_events = 0;  // every break the law reported (a contact re-bonded by pressing may break again)
  bool reached_max_strain = false;
  double mass_before = 0, mass_after = 0;             // [kg] (fracture keeps mass; physical, mass scaling divided out)
  long particles_after = 0;                           // granules at the end (fracture removes none)
  double mass_scaling = 1;                            // inertia multiplier of the crush
  // Largest F_eq / F_f of any intact granule over the crush (>= 1: a fracture).
  double largest_fracture_load_ratio = 0;
  double wall_time = 0;
  bool stopped = false;
};

CrushResult run_crush(const config::Case& c, const std::filesystem::path& compact_dir, const io::OutputDir& out,
                      const std::string& command, bool print_progress = true, const RunControl& control = {});
int run_crush_command(const config::Case& c, const std::filesystem::path& compact_dir, const io::OutputDir& out,
                      const std::string& command, const RunControl& control = {});

}  // namespace greenbody::dem
