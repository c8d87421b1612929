#pragma once
// Parameters of one fem run: plain structs whose initialisers are the
// defaults; filled from a case file by parameters_from_case() (fem/case.h) or
// directly by tests. SI units throughout.
#include <memory>
#include <string>
#include <vector>

#include "fem/material/material.h"
#include "fem/mesh.h"

namespace greenbody::fem {

struct MaterialParameters {
  std::string model = "j2";          // elastic | j2 | deshpande_fleck
  double youngs_modulus_Pa = 1e9;
  double poisson_ratio = 0.3;
  double yield_stress_Pa = 5e6;
  std::string hardening = "linear";  // linear | power | table
  double hardening_modulus_Pa = 0.0; // linear
  double hardening_eps0 = 0.01;      // power: sigma0 (1 + ep/eps0)^(1/m)
  double hardening_exponent = 5.0;   // power: m
  std::vector<double> table_eps_p;   // table
  std::vector<double> table_sigma_Pa;
  // --- porous granule (model = deshpande_fleck; issue 4 part 2) ---
  double yield_surface_alpha = 1.5;       // Deshpande-Fleck alpha (0: J2)
  double initial_relative_density = 0.48; // D0 of the virgin granule (Powder A, DESIGN.md)
  // --- end porous granule ---
};

struct ContactParameters {
  std::string kind = "granule_pair";  // granule_pair | plate
  double friction = 0.0;              // Coulomb coefficient (plate only)
  double penalty = 100.0;             // eps_N = penalty * E / l_face
  double tangential_penalty = 1.0;    // eps_T = tangential_penalty * E / l_face (friction)
};

// Bonded unloading of a granule pair (issue 4 part 1, fem/contact.h
// CohesiveLaw): the area in contact at h_max stays bonded to the symmetry
// plane (or to the plate of a plate test); the run unloads past zero force
// into tension until it separates.
struct BondParameters {
  double strength_Pa = 0.0;              // sigma_b; 0: no bond (exactly the unbonded unloading)
  double separation_energy_J_m2 = 0.0;   // G_b, work of separation per bonded area
  // Optional tangential bond (fem/contact.h MixedModeCohesiveLaw): tau_b; 0:
  // the bond acts normally only (exactly the law above). Only on the plate
  // (contact.kind = "plate"): on the symmetry plane of an equal pair the two
  // bonded surfaces slide alike, there is no relative slip to resist.
  double tangential_strength_Pa = 0.0;
  double tangential_separation_energy_J_m2 = 0.0;  // G_IIc; 0: = G_b
  unsigned int tension_steps = 40;       // steps over the expected tension branch (adaptive)
};

struct LoadingParameters {
  double h_max_over_R = 0.3;   // full approach h_max / R
  unsigned int load_steps = 20;
  bool unload = true;          // unload to zero force
  bool reload = false;         // reload to h_max after unloading
  unsigned int max_cutbacks = 10;  // consecutive step halvings before giving up
  unsigned int max_newton_iterations = 25;
  double residual_tolerance = 1e-9;  // ||r|| / force scale
  std::vector<double> h_values_over_R;  // if non-empty: load through exactly these h/R (no unload)
};

struct OutputParameters {
  std::string directory;        // empty: no files
  unsigned int vtu_every = 0;   // 0: only the final state (if directory set)
  bool verbose = true;          // Newton table on stdout
  std::string case_sha256;      // of the effective case, recorded in summary.json
};

struct Parameters {
  MeshSpec geometry;
  MaterialParameters material;
  ContactParameters contact;
  BondParameters bond;
  LoadingParameters loading;
  OutputParameters output;
  // F-bar (Q2/P0) against volumetric locking, see fem/kinematics.h. Its
  // tangent passes the FD check, but Newton does not converge with it in the
  // contact problems yet, so it is off by default (plain Q2, 3x3 Gauss).
  bool fbar = false;
  bool line_search = true;  // backtracking on the residual norm in Newton
  bool extrapolate = true;  // predictor: scaled last increment (same direction of loading)
};

std::shared_ptr<const Material> make_material(const MaterialParameters& p);

}  // namespace greenbody::fem
