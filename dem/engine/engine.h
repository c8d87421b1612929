#pragma once
// The DEM engine: granules, walls, Verlet lists with contact histories, and
// one velocity-Verlet step with rotation (LIGGGHTS/LAMMPS nve/sphere):
//
//   v += dt/2 F/m,  omega += dt/2 T/I,  x += dt v          (kick, drift)
//   walls move; the lists are rebuilt when something moved more than allowed
//   F, T from every contact at the new positions and half-step velocities
//   v += dt/2 F/m,  omega += dt/2 T/I                      (kick)
//
// The half-step velocities are exactly (x^{n+1} - x^n)/dt, so the tangential
// increment v_t dt handed to the law is the relative tangential displacement of
// the step (Verlet integration of the shear spring as in LAMMPS/LIGGGHTS).
//
// Contact kinematics (all contacts, particle-particle and particle-wall, go
// through one function and ContactLaw::evaluate_with):
//   body 1 = particle i, body 2 = particle j > i or the wall;
//   n   = unit normal from body 2 to body 1 (x_i - x_j, minimum image);
//   h   = R_i + R_j - |x_i - x_j|   (wall: R_i - d, d the centre-to-wall distance);
//   l_i = R_i - h/2, l_j = R_j - h/2 (wall: l_i = d, l_j = 0): centre-to-contact-plane arms;
//   v_c = (v_i + omega_i x (-l_i n)) - (v_j + omega_j x (l_j n))
//       = v_rel - (l_i omega_i + l_j omega_j) x n,   v_rel = v_i - v_j (or - v_wall);
//   dh/dt = -v_rel . n (> 0 closing);  v_t = v_c - (v_c . n) n;  du_t = v_t dt;
//   force on 1: F = F_N n + F_T, on 2: -F;  torque on 1: -l_i n x F_T, on 2: -l_j n x F_T.
//
// Determinism: the force of every contact is computed in parallel into its
// own slot of a contact array, and each particle then sums its contacts in the
// fixed order of the lists (own row, transposed row, walls) with no atomics. A
// run is therefore bitwise reproducible, and even the same for any number of
// threads.
//
// An unbonded contact's history is forgotten (reset) once its gap exceeds the
// skin: whether the pair is still a list candidate then depends on when the
// lists were rebuilt, so this rule makes the result independent of rebuilds.
// Bonded contacts stay in the lists until the law breaks the bond.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <limits>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dem/engine/contact_lists.h"
#include "dem/engine/particles.h"
#include "dem/engine/periodic_box.h"
#include "dem/engine/team_barrier.h"
#include "dem/engine/team_policy.h"
#include "dem/engine/time_step.h"
#include "dem/engine/walls.h"
#include "dem/law/contact_law.h"

namespace greenbody::dem {

struct EngineSettings {
  double time_step = 0;            // dt [s]
  double skin = 0;                 // Verlet skin [m]
  Vec3 gravity = Vec3::Zero();     // [m/s^2]
  PeriodicBox box;                 // periodic directions
  double particle_friction = 0.5;  // Coulomb coefficient of particle-particle contacts
  bool particle_bonding = true;    // may particle-particle contacts bond
  double rayleigh_fraction_limit = 0.3;      // refuse dt > this x T_R
  double stiffness_approach_over_radius = 0.1;  // h/R at which k_max is taken for the stable step
  // Below this many particles the engine runs on one thread: a team's fork and
  // barriers cost more than they save (results do not depend on it).
  std::size_t parallel_threshold = 1000;
  // Renumber the particles in cell order at setup, so that neighbours are
  // near in memory (the force loop and the reduction then hit the cache).
  // Particle indices change: original_index() maps them back.
  bool sort_particles = false;
  // Accumulate the frictional (sliding) work, slip_energy() (energy balance
  // tests and diagnostics; off: the force loop does not look at it).
  bool track_slip_energy = false;
  // With more than one thread requested (omp_get_max_threads()): run on one
  // thread whenever that has been measured faster (a core shared with another
  // process), probing the other size now and then (team_policy.h). The same
  // bits either way; off: always the requested team (tests, timings).
  bool adaptive_team = false;
  TeamPolicySettings team_policy;
  // Without slip tracking: evaluate the touching pairs in batches, several
  // contacts per vector operation (pair_batch.h; Hertz–Mindlin and the
  // dissipative families). The same bits as the scalar loop (off: the scalar
  // loop, for the tests that compare both).
  bool batch_contacts = true;
};

// What the force loop leaves for each pair contact: the force on body 1 and
// the torque on body 2 (torques are -l n x F_T with the arm l = R - h/2 of
// each body; body 1's own torque is summed in the force loop itself).
struct PairForce {
  Vec3 force = Vec3::Zero();
  Vec3 second_torque = Vec3::Zero();
};
// ... and for each wall contact: the force and torque on the particle.
struct WallForce {
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
};

// Wall-clock seconds spent in each phase of the steps and force evaluations
// so far, taken on the calling thread at the phase boundaries, the waits at
// the barriers included (an imbalance between threads shows in the phase
// where it happens). Diagnostics only: not checkpointed.
struct PhaseSeconds {
  double drift = 0;      // a team's first kick and drift, the displacement check, the walls' motion
  double rebuild = 0;    // the neighbour lists (cell list, history merge, transpose)
  double forces = 0;     // every contact's force into its slot (pairs, then walls)
  double reduction = 0;  // each particle's sum of its slots, the closing kick, the next step's kick and drift
  double walls = 0;      // the walls' total forces (one thread, fixed order)
};

class Engine {
 public:
  Engine(ContactLaw law, Particles particles, std::vector<Wall> walls, EngineSettings settings);

  // Checks the time step (throws std::invalid_argument above the stable
  // step), builds the lists and evaluates the forces of the initial state
  // (without advancing any tangential spring). Called by the first step().
  void setup();
  // One step, or `steps` steps on one OpenMP team (one fork and join for
  // all of them, list rebuilds included: the team waits at the engine's own
  // barriers, team_barrier.h). The same bits either way. With settings().adaptive_team
  // the team is the requested one or a single thread, whichever
  // team_policy.h measures faster, chosen between segments.
  void step();
  void run(long steps);

  // Rebuilds the lists now (the engine does so by itself when needed).
  void rebuild_lists();
  // Evaluates every contact for the current state, the relative motion over
  // `interval` being the current velocities x interval (0: no motion, only h
  // changes the histories), and sums forces and torques (+ gravity).
  void compute_forces(double interval);

  const Particles& particles() const { return particles_; }
  // Direct access, e.g. to prescribe a motion in tests; call compute_forces after.
  Particles& particles() { return particles_; }
  const std::vector<Wall>& walls() const { return walls_; }
  std::vector<Wall>& walls() { return walls_; }
  const ContactLaw& law() const { return law_; }
  const EngineSettings& settings() const { return settings_; }
  // A new time step (checked against the stable step, std::invalid_argument above it).
  void set_time_step(double dt);
  const ContactLists& lists() const { return lists_; }
  const TimeStepLimits& time_step_limits() const { return limits_; }

  // The index particle i had in the Particles handed to the constructor.
  std::size_t original_index(std::size_t i) const { return original_index_.empty() ? i : original_index_[i]; }

  double time() const { return time_; }
  long steps_done() const { return steps_; }
  long rebuilds() const { return rebuilds_; }
  const PhaseSeconds& phase_seconds() const { return phase_seconds_; }
  // Steps run so far on each team size: [t] = steps on t threads (sizes never
  // used hold 0). With adaptive_team, the policy's probes and switches.
  // Diagnostics only: not checkpointed.
  const std::vector<long>& steps_on_team() const { return steps_on_team_; }
  const TeamPolicy& team_policy() const { return team_policy_; }

  // The contact force on i from j (i < j or i > j), zero if they do not touch
  // or are not list candidates; the same for a wall contact.
  Vec3 pair_force(std::size_t i, std::size_t j) const;
  Vec3 wall_contact_force(std::size_t i, std::size_t wall) const;
  // The history of a contact, or null if not a candidate: a copy joined from
  // the lists' two parts (contact_lists.h), valid until the next call of
  // either (not for concurrent callers).
  const ContactHistory* pair_history(std::size_t i, std::size_t j) const;
  const ContactHistory* wall_history(std::size_t i, std::size_t wall) const;

  // Particle-particle contacts with h > 0 and their count per particle
  // (coordination number Z = 2 contacts / N, walls not counted).
  long touching_pairs() const;
  // Elastic energy stored in the tangential springs, sum |F_s|^2 / (2 k_t) [J].
  double tangential_spring_energy() const;
  // With settings().track_slip_energy: the energy the tangential model took
  // out, summed over every contact and evaluation since the engine was made:
  // the work of friction (ContactResponse::slip_energy, mean friction force x
  // slip) less the energy the shear springs gained when k_t changed with the
  // contact radius at a fixed stored displacement (the liggghts rule is not
  // conservative, contact.h), in a fixed order (the same for any thread
  // count) [J]. Not checkpointed.
  double slip_energy() const { return slip_energy_; }
  // Heap memory held by the engine (particles, lists, histories, contact arrays).
  std::size_t memory_bytes() const;

  // Granule-granule contacts holding an intact bond.
  long intact_bonds() const;

  // Love–Weber average stress of every granule from the last force
  // evaluation, sigma_i = (1/V_i) sum_c sym(f_c (x) x_c) (Love 1927; Weber 1966;
  // Christoffersen, Mehrabadi & Nemat-Nasser 1981), f_c the contact force on
  // the granule and x_c the branch vector from its centre to the contact
  // point: -(R_i - h/2) n for a pair at approach h (each granule flattened by
  // h/2, the force loop's torque arm), -d n for a wall at distance d = R_i - h
  // from the centre; V_i = 4/3 pi R_i^3, the undeformed volume, walls included.
  // Tension positive: a granule squeezed between two plates by F, each contact
  // at approach h, has sigma_zz = -3F (1 - h/R_i)/(2 pi R_i^2) exactly.
  void love_weber_stress(std::vector<Eigen::Matrix3d>& stress) const;

  // Particle fracture (post-fracture behaviour, README "Particle fracture"):
  // every bond of granule i breaks and it bonds no more, and the magnitude of
  // each of its contact forces is capped at force_cap from the next force
  // evaluation on (mass, size and position are kept). Until a first granule
  // fractures the force loop looks at no per-granule state.
  void fracture_particle(std::size_t i, double force_cap);
  bool fractured(std::size_t i) const { return !force_cap_.empty() && force_cap_[i] < kNoCap; }
  long fractured_count() const { return fractured_count_; }
  // Bonds broken so far (by the law, in tension or shear, and by fracture),
  // counted as events: a contact that bonds again and breaks again counts twice.
  long bond_breaks() const { return bond_breaks_; }

  // Checkpoints: everything the next step depends on (particles with their
  // forces, walls with their control, lists with every contact history,
  // fracture state, time and step counters), bit for bit. restore_state needs
  // an engine built with the same law and settings; it replaces particles,
  // walls and lists. replace_walls swaps in new walls (their contact
  // histories start afresh) and keeps the granule-granule histories.
  void save_state(std::ostream& out) const;
  void restore_state(std::istream& in, const std::string& name);
  void replace_walls(std::vector<Wall> walls);
  // Drops the granules with keep[i] == 0 (e.g. loose granules that left an
  // ejected compact) and rebuilds; the others keep their order, histories
  // and fracture state. Returns how many were dropped.
  long drop_particles(const std::vector<char>& keep);

 private:
  // The force evaluation; with kick > 0 the closing half kick v += kick F/m
  // (and omega) is fused into the per-particle sum. The order of each
  // particle's sum is fixed, whatever the team: gravity, its own row (the
  // contacts where it is body 1) in entry order, its contacts as body 2 in
  // descending order of body 1, then its walls. contact_forces visits a
  // block's rows from the last to the first, so a contact whose body 2 is in
  // the same block is subtracted from body 2 at once (its row is done, the
  // lower rows come after); sum_forces adds the contacts whose body 1 is in
  // an earlier block (from their slots, after the barrier: they are the
  // lowest body 1s, so they come last) and the walls. One thread: no slot is
  // read back at all.
  //
  // Threads: one team per step (step() runs the drift, the forces and the
  // sums in one parallel region; evaluate() the forces and sums), each thread
  // always on the same block of particles, rows_of_thread_ (contiguous, of
  // about equal contact counts, cut at every rebuild): a thread finds its
  // rows, histories and slots in its own cache from one step to the next
  // (a dynamic schedule handed them to either core, the data following).
  // The result does not depend on the cut: each contact is evaluated once
  // into its slot and each particle sums its slots in list order.
  void evaluate(double interval, double kick);
  // Up to `steps` steps in one parallel region, two barriers a step (after
  // the drift: the forces need every position and the rebuild decision every
  // displacement; after the forces: the sums need every slot). A thread's
  // next drift needs only its own block's sums, so it is fused into them
  // (one pass per particle: sum, closing kick, next opening kick, drift), and
  // the master's wall totals, counters and wall motion need the slots only:
  // no barrier between the sums and the next step. When a drift leaves the
  // lists outdated the team rebuilds them itself (rebuild_on_team) and goes
  // on.
  void team_steps(long steps);
  template <class Normal>
  void contact_forces(const Normal& normal, double interval, std::size_t begin, std::size_t end);
  template <class Rows>
  void batched_pair_rows(Rows& rows, std::size_t begin, std::size_t end);
  template <class Then>
  void sum_forces(double kick, std::size_t begin, std::size_t end, const Then& then);
  void finish_evaluation();
  int team_size() const;
  void cut_rows(int threads);
  // rebuild_lists, called by every thread of the current team (the build's
  // phases wait at barrier_); leaves new blocks (my_rows()) for the team.
  void rebuild_on_team();
  // The calling thread's block [first, second) inside a team.
  std::pair<std::size_t, std::size_t> my_rows() const;
  bool lists_outdated(double largest_particle_displacement) const;
  void sort_particles();
  // Enough particles for a team to pay (settings_.parallel_threshold).
  bool team_pays() const { return particles_.size() >= settings_.parallel_threshold; }
  // The lists' build runs its parallel loops too: only when the steps run on
  // a team (an adaptive team of one must not fork the build either).
  bool parallel() const { return team_size() > 1; }

  ContactLaw law_;
  Particles particles_;
  std::vector<Wall> walls_;
  EngineSettings settings_;
  TimeStepLimits limits_;
  ContactLists lists_;
  // Unconstructed on resize (contact_lists.h): rebuild_lists clears them on the team.
  UninitializedVector<PairForce> pair_forces_;
  UninitializedVector<std::uint8_t> pair_touching_;  // 1: the entry carries a force this evaluation
  UninitializedVector<WallForce> wall_forces_;
  std::vector<std::uint32_t> original_index_;  // empty: not renumbered
  std::vector<std::size_t> rows_of_thread_;  // thread t: particles [t], [t + 1)
  std::vector<double> largest_step_;  // per thread, 8 apart (own cache line): squared drift from the build
  // The cut's measured correction (cut_rows): each thread's share of the
  // modelled work, and its busy seconds (not waiting) since the last cut,
  // 8 apart. Timing only ever moves the cut, never a result.
  std::vector<double> work_share_;
  std::vector<double> busy_seconds_;
  TeamBarrier barrier_;  // the team's waits inside step()/run()/evaluate()
  PhaseSeconds phase_seconds_;
  TeamPolicy team_policy_;
  std::vector<long> steps_on_team_;
  static constexpr double kNoCap = std::numeric_limits<double>::infinity();
  std::vector<double> force_cap_;  // per granule; empty until one fractures
  mutable ContactHistory history_copy_;  // what pair_history/wall_history point to
  long fractured_count_ = 0;
  long bond_breaks_ = 0;
  std::vector<double> slip_rows_;  // with track_slip_energy: per particle, its pair row then its walls
  double slip_energy_ = 0;
  double time_ = 0;
  long steps_ = 0;
  long rebuilds_ = 0;
  bool ready_ = false;
};

}  // namespace greenbody::dem
