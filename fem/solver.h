#pragma once
// Axisymmetric (r-z) quasi-static finite-strain solver, total Lagrangian, Q2
// displacements (full 3x3 Gauss; the hoop stretch 1 + u_r/r enters F; every
// integral weighted by 2 pi r, so forces are full forces, never per radian).
//
// Structure after deal.II step-44 (parameter structs, Newton with a
// one-line-per-iteration table, quadrature-point history) and step-42 (rigid
// obstacle; here a penalty formulation, see fem/contact.h).
//
// Linear algebra: PETScWrappers::MPI::SparseMatrix / Vector, direct solve with
// MUMPS (PETScWrappers::SparseDirectMUMPS). This version runs on one MPI rank
// (the matrix and vectors are PETSc objects on MPI_COMM_WORLD, so going to a
// distributed triangulation changes the ownership setup only).
//
// Loading: the loaded boundary (equator of the half granule, top of the
// cylinder) moves by u_z = -h/2; h is the full approach.
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/vector.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fem/granule_stress.h"
#include "fem/contact.h"
#include "fem/material/material.h"
#include "fem/parameters.h"

namespace greenbody::fem {

// The load program could not continue (too many cutbacks).
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CurvePoint {
  double h = 0.0;               // full approach, m
  double F = 0.0;               // full axial force, N (compression > 0)
  double a = 0.0;               // contact radius (deformed), m
  std::string phase;            // load | unload | reload | tension (F < 0, bonded)
  double dissipation = 0.0;     // accumulated plastic dissipation, J
  double F_reaction = 0.0;      // reaction on the loaded boundary, N (check of F)
  double max_penetration = 0.0; // m
  double bonded_radius = 0.0;   // sqrt(intact bonded area / pi) (bond), m
};

// One contact quadrature point in contact, at the last assembly.
struct ContactSample {
  std::size_t index = 0;       // stable id of the contact quadrature point
  double X_r = 0.0, x_r = 0.0; // reference and deformed radial position, m
  double pressure = 0.0;       // nominal normal pressure, Pa
  double traction = 0.0;       // nominal radial friction traction on the granule, Pa
  bool slip = false;           // Coulomb slip (else stick; false also without friction)
  bool bonded = false;         // an intact bond (bond.strength_Pa > 0, unloading)
  bool bond_damaged = false;   // an intact bond past its peak (kappa > Delta_0)
  double bond_slip = 0.0;      // x_r - x_r at bonding of a bonded point (0 otherwise), m
};

struct RunSummary {
  double h_max = 0.0, F_max = 0.0, h_residual = 0.0, a_max = 0.0;
  double max_penetration_over_a = 0.0, max_penetration = 0.0;  // m
  unsigned int steps = 0, newton_iterations = 0, cutbacks = 0, failed_steps = 0;
  unsigned int release_solves = 0;  // contact-free trials that bracketed the release point
  double wall_time_s = 0.0;
  unsigned int n_dofs = 0, n_cells = 0;
  // bond (zero without one): largest tension, tensile area of the curve
  // int_{F<0} |F| |dh|, radius of the area bonded at h_max, fixed-approach
  // relaxation passes through unstable crack jumps
  double pull_off_force = 0.0, work_of_separation = 0.0, bonded_radius = 0.0;
  unsigned int bond_relaxations = 0;
  // largest |x_r - x_r at bonding| of an intact bonded point over the
  // accepted states (the slip of the bonded surface), m
  double max_bond_slip = 0.0;
};

class AxisymmetricSolver {
 public:
  explicit AxisymmetricSolver(const Parameters& p, std::shared_ptr<const Material> material = nullptr);
  ~AxisymmetricSolver();

  // Full load program of p.loading (load, unload to zero force, reload).
  // Writes curve.csv / summary.json / VTU into p.output.directory if set.
  void run();

  // One equilibrium solve at full approach h starting from the last accepted
  // state. On success the state is NOT yet accepted; call accept() or reject().
  bool solve_at(double h);
  // Adaptive sub-steps (with cutbacks) from the accepted h to h_target, each
  // accepted; throws SolverError after loading.max_cutbacks. With
  // stop_at_zero_force, stops at the release point (returns false then).
  bool advance_to(double h_target, const std::string& phase, bool stop_at_zero_force);
  void accept();
  void reject();

  // Quantities of the last successful solve_at().
  double force() const { return F_contact_; }
  double reaction_force() const { return F_reaction_; }
  double contact_radius() const;
  double max_penetration() const { return max_penetration_; }
  double plastic_dissipation() const { return dissipation_; }
  double accepted_h() const { return h_accepted_; }
  // Deformed radius of the point (R, z_ref) on the lateral surface (cylinder).
  double deformed_radius_at(double z_ref) const;
  // Contact points carrying pressure at the last assembly (after a converged
  // solve_at(): the converged state).
  const std::vector<ContactSample>& contact_samples() const { return contact_samples_; }
  const std::vector<double>& last_residual_history() const { return residual_history_; }
  unsigned int last_iterations() const { return last_iterations_; }

  const std::vector<CurvePoint>& curve() const { return curve_; }
  // Bond (issue 4 part 1): bonds the surface inside the contact radius of
  // the accepted state (called at h_max); the intact bonded area (deformed area
  // at bonding) of the last assembly; the number of intact bonds.
  void form_bonds();
  double intact_bond_area() const { return bond_area_intact_; }
  double bonded_area() const { return bond_area_total_; }
  unsigned int intact_bonds() const { return n_intact_bonds_; }
  // Hold the damage at the accepted state (secant law) in the next solves.
  void freeze_bond_damage(bool frozen) { bond_frozen_ = frozen; }
  // Largest opening Delta above the accepted damage kappa at the last
  // assembly, relative to Delta_f (> 0: the frozen state violates the law).
  double bond_overshoot() const { return bond_overshoot_; }
  // Fracture quantities of the current state (fem/granule_stress.h), and those
  // of every recorded step (rows of granule_stress.csv).
  GranuleStress granule_stress(const std::string& phase = "") const;
  const std::vector<GranuleStress>& granule_stress_history() const { return granule_stress_; }
  const RunSummary& summary() const { return summary_; }
  unsigned int n_dofs() const;

  void write_vtu(const std::string& directory, unsigned int index, double h);

  // Consistency of the assembled tangent: at the last accepted state plus a
  // perturbation of size `amplitude` (m, pseudo-random, free dofs only),
  // compares K v with the central difference of the residual along v.
  // Returns max |K v - FD| / max |K v| over the free dofs.
  double tangent_fd_error(double amplitude, double step);

 private:
  struct AssemblyResult {
    bool material_ok = true;
    double residual_norm = 0.0;
    unsigned int contact_changes = 0, n_active = 0, n_slip = 0, n_plastic = 0, plastic_changes = 0;
  };
  void setup_system();
  void make_constraints(double increment_z);
  AssemblyResult assemble(bool first_iteration);
  void record(const std::string& phase);
  double program_fraction_done(const std::string& phase) const;  // of the load program (progress ETA)
  double release_tolerance() const;
  double next_release_trial(double h_released) const;
  void log(const std::string& s) const;
  void run_tension();
  // How a bond opens on this contact kind: the one place that decides it per
  // contact.kind (a new kind is added here). Normal opening Delta_n per unit
  // gap: 2 on the symmetry plane of a pair (the mirror granule opens by the
  // same g), 1 on the rigid plate (the plate stays put). Relative slip of the
  // bonded surfaces: none on the pair's mirror plane (both granules slide
  // alike, so a tangential bond cannot act), Delta_s = x_r - x_r at bonding
  // on the plate.
  struct BondKinematics {
    double opening_per_gap = 2.0;
    bool relative_slip = false;
  };
  BondKinematics bond_kinematics() const;
  CohesiveLaw cohesive_law(double eps_n) const;  // bond: from zero force through pull-off to separation
  MixedModeCohesiveLaw mixed_mode_law(double eps_n) const;  // bond with bond.tangential_strength_Pa > 0
  // Admissibility of the bond laws for the penalty eps_n of one contact face
  // (form_bonds): the softening no steeper than the elastic rise, at every
  // mode mix with a tangential bond; throws SolverError naming the keys.
  void check_bond_laws(double eps_n) const;
  bool tangential_bond() const { return prm_.bond.tangential_strength_Pa > 0.0; }
  double force_scale() const;

  Parameters prm_;
  std::shared_ptr<const Material> material_;
  dealii::Triangulation<2> tria_;
  dealii::FESystem<2> fe_;
  dealii::DoFHandler<2> dof_;
  dealii::MappingQ<2> mapping_;
  dealii::AffineConstraints<double> constraints_hom_, constraints_inhom_;
  dealii::PETScWrappers::MPI::SparseMatrix K_;
  dealii::PETScWrappers::MPI::Vector rhs_, du_petsc_;
  dealii::Vector<double> u_, u_accepted_, residual_hom_;
  std::vector<bool> loaded_z_dof_;
  std::vector<History> hist_old_, hist_new_;
  std::vector<char> active_, active_accepted_;  // per contact quadrature point
  std::vector<ContactSample> contact_samples_;
  std::vector<double> anchor_, anchor_accepted_;  // friction: stick position on the plate (x_r), per contact QP
  std::vector<double> bond_ratio_;                // bond: deformed/reference area at bonding, 0 = not bonded
  std::vector<double> bond_gap_;                  // bond: gap at bonding (> 0 at the contact edge), m
  std::vector<double> kappa_, kappa_accepted_;    // bond: largest opening Delta (damage history), m
  std::vector<double> bond_xr_;                   // bond: deformed radius at bonding (tangential bond), m
  std::vector<double> damage_, damage_accepted_;  // bond: damage d of the mixed-mode law (tangential bond)
  bool bond_frozen_ = false;
  double bond_area_total_ = 0.0, bond_area_intact_ = 0.0, bond_overshoot_ = 0.0;
  unsigned int n_intact_bonds_ = 0;
  std::vector<char> plastic_;                   // per cell quadrature point, last assembly
  std::vector<unsigned char> flips_;            // status flips in the current step
  unsigned int newton_iteration_ = 0;
  double h_accepted_ = 0.0, h_trial_ = 0.0;
  dealii::Vector<double> du_last_;  // last accepted increment (predictor)
  double dh_last_ = 0.0;
  double F_contact_ = 0.0, F_reaction_ = 0.0, max_penetration_ = 0.0, dissipation_ = 0.0;
  double F_contact_acc_ = 0.0;
  double h_previous_ = 0.0, F_contact_previous_ = 0.0;  // the accepted state before the last one
  double F_max_run_ = 0.0;  // largest accepted |F| of the run (residual scale)
  double run_started_s_ = -1.0;  // steady clock (s) at run(); < 0: not in run() (no ETA)
  std::vector<double> residual_history_;
  unsigned int last_iterations_ = 0;
  std::vector<CurvePoint> curve_;
  std::vector<GranuleStress> granule_stress_;
  RunSummary summary_;
  unsigned int vtu_count_ = 0;
  std::vector<std::pair<double, std::string>> vtu_records_;
};

}  // namespace greenbody::fem
