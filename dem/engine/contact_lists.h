#pragma once
// Verlet lists with the contact histories they carry.
//
// Pair candidates: every pair i < j with |x_i - x_j| < R_i + R_j + skin when
// the list is built, and every pair holding an intact bond however far it has
// opened (the law breaks bonds, not the list), stored row by row (compressed
// sparse rows): row i holds its partners j > i in ascending order, and the
// history of each pair sits beside it, split in two parallel arrays: the
// ContactState every contact reads each step (48 B: h_max, shear spring,
// bond state) and, only for law families that have one, the ContactBranchCache
// (88 B: unloading branch, bond envelope, bond damage), which Hertz–Mindlin
// never reads (the benchmark's law: 136 B -> 48 B per candidate, and the
// force loop streams a third of the bytes). Wall candidates: every
// (particle, wall) with a gap below the skin or an intact bond, in rows of
// ascending wall index. Histories are therefore keyed by the ordered pair
// (i, j) or (i, wall), and a rebuild merges each new sorted row with the old
// one (a linear merge per row, independent across rows), so a contact keeps
// its history through any number of rebuilds.
//
// Candidates are found with a cell list (Allen & Tildesley 1987, sec. 5.3.2;
// LAMMPS "neighbor bin"): cells at least one largest cutoff 2 R_max + skin
// wide, so the 27 cells around a particle's own hold all its partners whatever
// the size ratio (small granules merely share a cell with more others).
//
// The transposed index (for each particle, the entries where it is the second
// body j, in ascending i) lets the force reduction visit every contact of a
// particle in a fixed order without atomics: results are bitwise the same for
// any thread count.
//
// A build runs wholly on an OpenMP team (contact_lists.cpp: the cell fill and
// the transpose as stable counting sorts, the offsets as running sums, rows
// and merge per row, the new arrays first written by the thread owning them),
// with the same lists for any team; what it replaces is released as soon as
// it is no longer read, so that the old and new histories are the only large
// arrays that coexist (peak memory, issue 6).
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "dem/engine/particles.h"
#include "dem/engine/periodic_box.h"
#include "dem/engine/team_barrier.h"
#include "dem/engine/walls.h"

namespace greenbody::dem {

// The part of a ContactHistory that every contact reads and writes each step.
struct ContactState {
  double h_max = 0;
  Vec3 tangential_force = Vec3::Zero();
  double tangential_stiffness = 0;
  BondState bond = BondState::none;
};
// The rest: cached branches of h_max and the bond's damage (contact.h).
struct ContactBranchCache {
  UnloadingBranch unloading;
  BondEnvelope bond_envelope;
  double bond_opening_max = 0;
};
// Whether a law family needs the branch cache: only an elastic law without
// bonds (Hertz) does without (normal_update reads nothing but h_max for it).
template <class Normal>
constexpr bool keeps_branch_cache() {
  return !(Normal::retraces_loading && !Normal::can_bond);
}
// The law's ContactHistory from the two parts (cache null: its defaults) and back.
inline ContactHistory join_history(const ContactState& s, const ContactBranchCache* c) {
  ContactHistory h;
  h.h_max = s.h_max;
  h.tangential_force = s.tangential_force;
  h.tangential_stiffness = s.tangential_stiffness;
  h.bond = s.bond;
  if (c) {
    h.unloading = c->unloading;
    h.bond_envelope = c->bond_envelope;
    h.bond_opening_max = c->bond_opening_max;
  }
  return h;
}
inline void split_history(const ContactHistory& h, ContactState& s, ContactBranchCache* c) {
  s.h_max = h.h_max;
  s.tangential_force = h.tangential_force;
  s.tangential_stiffness = h.tangential_stiffness;
  s.bond = h.bond;
  if (c) {
    c->unloading = h.unloading;
    c->bond_envelope = h.bond_envelope;
    c->bond_opening_max = h.bond_opening_max;
  }
}

// An allocator that leaves the elements of `resize(n)` unconstructed (a
// value given, as in assign(n, x) or push_back(x), is copied as usual). The
// lists and the engine's contact slots are rebuilt every few tens of steps
// and then written element by element by the OpenMP team: with std::vector's
// value-initialising resize one thread would first fill (and page in) every
// new array alone, a serial pass as long as the parallel merge (issue 6).
// Whoever resizes must construct every element before it is read.
template <class T>
struct UninitializedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <class U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U*) noexcept {
    static_assert(std::is_trivially_destructible_v<U>, "elements left unconstructed must not need a destructor");
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <class T>
using UninitializedVector = std::vector<T, UninitializedAllocator<T>>;

// The calling thread's contiguous share [first, second) of `count` items in
// its OpenMP team (equal static blocks; the whole range outside a team).
std::pair<std::size_t, std::size_t> thread_share(std::size_t count);

namespace binary {
class Writer;
class Reader;
}  // namespace binary

class ContactLists {
 public:
  using Index = std::uint32_t;

  // Keep the branch caches (default) or only the per-step state (set before
  // the first build or load: an engine sets it from its law's family).
  void set_branch_cache(bool keep) { branch_cache_ = keep; }
  bool has_branch_cache() const { return branch_cache_; }

  // Rebuilds both lists for the current positions, carrying over the history
  // of every pair that is still a candidate. `parallel`: use the OpenMP team
  // (the lists do not depend on it).
  void build(const Particles& particles, const std::vector<Wall>& walls, const PeriodicBox& box, double skin,
             bool parallel = true);
  // The same build called by every thread of the current OpenMP team (e.g.
  // the engine's step loop, which then need not leave its team), its phases
  // separated by `barrier`; the same lists for any team. It cannot throw
  // what build() refuses: call check_build first, outside the team.
  void build_on_team(const Particles& particles, const std::vector<Wall>& walls, const PeriodicBox& box, double skin,
                     TeamBarrier& barrier);
  // Throws what a build refuses: 2^32 particles or more, a periodic length
  // under three cutoffs 3 (2 R_max + skin).
  void check_build(const Particles& particles, const PeriodicBox& box, double skin) const;

  // Largest displacement of a particle and of a wall since the last build [m].
  double largest_particle_displacement(const Particles& particles, const PeriodicBox& box,
                                       bool parallel = true) const;
  double largest_wall_displacement(const std::vector<Wall>& walls) const;

  // Where particle i was at the last build (to tell when to rebuild).
  const Vec3& position_at_build(std::size_t i) const { return position_at_build_[i]; }
  const Vec3* position_at_build_data() const { return position_at_build_.data(); }
  bool built_for(std::size_t particles, std::size_t walls) const {
    return position_at_build_.size() == particles && wall_point_at_build_.size() == walls &&
           pair_offsets_.size() == particles + 1;
  }

  // Row i of the pair list: entries [pair_begin(i), pair_end(i)).
  Index pair_begin(std::size_t i) const { return pair_offsets_[i]; }
  Index pair_end(std::size_t i) const { return pair_offsets_[i + 1]; }
  Index partner(Index entry) const { return pair_partner_[entry]; }
  // The whole history of an entry (a copy, joined from its two parts).
  ContactHistory pair_history(Index entry) const { return join_history(pair_state_[entry], pair_cache(entry)); }
  ContactState& pair_state(Index entry) { return pair_state_[entry]; }
  const ContactState& pair_state(Index entry) const { return pair_state_[entry]; }
  // Entries where particle j is the second body.
  Index second_begin(std::size_t j) const { return second_offsets_[j]; }
  Index second_end(std::size_t j) const { return second_offsets_[j + 1]; }
  Index second_entry(Index k) const { return second_entries_[k]; }

  Index wall_begin(std::size_t i) const { return wall_offsets_[i]; }
  Index wall_end(std::size_t i) const { return wall_offsets_[i + 1]; }
  Index wall_of(Index entry) const { return wall_index_[entry]; }
  ContactHistory wall_history(Index entry) const { return join_history(wall_state_[entry], wall_cache(entry)); }
  ContactState& wall_state(Index entry) { return wall_state_[entry]; }
  const ContactState& wall_state(Index entry) const { return wall_state_[entry]; }

  // The raw arrays, for the engine's inner loops: offsets as pair_begin(0)
  // onwards (n + 1 of them), partners and histories by entry.
  const Index& pair_begin_ref() const { return pair_offsets_[0]; }
  const Index* partner_data() const { return pair_partner_.data(); }
  ContactState* pair_state_data() { return pair_state_.data(); }
  ContactState* wall_state_data() { return wall_state_.data(); }
  // Null without branch caches.
  ContactBranchCache* pair_cache_data() { return branch_cache_ ? pair_cache_.data() : nullptr; }
  ContactBranchCache* wall_cache_data() { return branch_cache_ ? wall_cache_.data() : nullptr; }
  const ContactBranchCache* pair_cache(Index entry) const { return branch_cache_ ? &pair_cache_[entry] : nullptr; }
  const ContactBranchCache* wall_cache(Index entry) const { return branch_cache_ ? &wall_cache_[entry] : nullptr; }
  const Index& second_begin_ref() const { return second_offsets_[0]; }
  const Index* second_data() const { return second_entries_.data(); }
  const Index& wall_begin_ref() const { return wall_offsets_[0]; }

  std::size_t pair_entries() const { return pair_partner_.size(); }
  // Whether the transposed index is there for every row (not after drop_particles until the next build).
  bool transposed() const { return second_offsets_.size() == pair_offsets_.size(); }
  std::size_t wall_entries() const { return wall_index_.size(); }
  // Entry of the pair (i, j) (either order) or of (i, wall); -1 if not a candidate.
  long find_pair(std::size_t i, std::size_t j) const;
  long find_wall(std::size_t i, std::size_t wall) const;

  std::size_t memory_bytes() const;

  // The lists exactly as they are (rows, histories, build positions), for a
  // checkpoint that resumes bit for bit.
  void save(binary::Writer& out) const;
  void load(binary::Reader& in);
  // Drops the wall rows and their histories (the walls were replaced); the
  // next build starts them afresh.
  void forget_walls();
  // Renumbers after granules were dropped: new_index[i] is i's new index or
  // -1; pairs with a dropped granule go, the others keep their histories (the
  // wall rows go too). The next build() completes the lists.
  void drop_particles(const std::vector<long>& new_index, std::size_t kept);

 private:
  void build_pairs(const Particles& particles, const PeriodicBox& box, double skin, TeamBarrier& barrier);
  void build_walls(const Particles& particles, const std::vector<Wall>& walls, double skin, TeamBarrier& barrier);

  using IndexVector = UninitializedVector<Index>;
  // What the threads of a build share (made by thread 0 between barriers,
  // empty outside a build): the new rows (pairs, then walls), the cell list,
  // counting-sort tallies, running-sum blocks, each thread's extent.
  struct BuildScratch {
    IndexVector new_offsets, new_partner;  // new_partner: a wall row's wall indices in build_walls
    UninitializedVector<ContactState> new_state;
    UninitializedVector<ContactBranchCache> new_cache;
    IndexVector cell_of, cell_start, members, tally;
    std::vector<Index> block_sums;
    std::vector<double> extent;  // per thread: lowest x, y, z, highest x, y, z
  };
  BuildScratch scratch_;
  IndexVector pair_offsets_{0}, pair_partner_;
  bool branch_cache_ = true;
  UninitializedVector<ContactState> pair_state_;
  UninitializedVector<ContactBranchCache> pair_cache_;  // empty without branch caches
  IndexVector second_offsets_{0}, second_entries_;
  IndexVector wall_offsets_{0}, wall_index_;
  UninitializedVector<ContactState> wall_state_;
  UninitializedVector<ContactBranchCache> wall_cache_;
  std::vector<Vec3> position_at_build_;
  std::vector<Vec3> wall_point_at_build_;
};

}  // namespace greenbody::dem
