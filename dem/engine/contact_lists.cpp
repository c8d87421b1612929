#include "dem/engine/contact_lists.h"

#include "dem/engine/binary_io.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace greenbody::dem {

std::pair<std::size_t, std::size_t> thread_share(std::size_t count) {
  const auto t = static_cast<std::size_t>(omp_get_thread_num());
  const auto threads = static_cast<std::size_t>(omp_get_num_threads());
  return {count * t / threads, count * (t + 1) / threads};
}

namespace {

using Index = ContactLists::Index;

// Copies into the new rows the histories (state, and branch cache if kept)
// of the entries the old rows shared with them, and constructs the others
// as fresh histories (the new rows' storage is unconstructed). Both rows are
// sorted by key, so one linear merge suffices.
template <class Key>
void merge_row(const Key* old_keys, const ContactState* old_state, const ContactBranchCache* old_cache,
               std::size_t old_count, const Key* new_keys, ContactState* new_state, ContactBranchCache* new_cache,
               std::size_t new_count) {
  std::size_t a = 0;
  for (std::size_t b = 0; b < new_count; ++b) {
    while (a < old_count && old_keys[a] < new_keys[b]) ++a;
    const bool shared = a < old_count && old_keys[a] == new_keys[b];
    ::new (static_cast<void*>(new_state + b)) ContactState(shared ? old_state[a] : ContactState{});
    if (new_cache)
      ::new (static_cast<void*>(new_cache + b)) ContactBranchCache(shared ? old_cache[a] : ContactBranchCache{});
  }
}

template <class T, class A>
std::size_t bytes(const std::vector<T, A>& v) {
  return v.capacity() * sizeof(T);
}
template <class V>
void release(V& v) {
  V().swap(v);
}

// Called by every thread of a team (or alone outside one): a[0, count) :=
// its running (inclusive) sums. Each thread sums its block, then adds the
// totals of the blocks before it: the same integers as the serial loop.
// block_sums: one per thread, shared.
void team_running_sum(Index* a, std::size_t count, Index* block_sums, TeamBarrier& barrier) {
  const auto [begin, end] = thread_share(count);
  const int t = omp_get_thread_num();
  Index sum = 0;
  for (std::size_t i = begin; i < end; ++i) sum += a[i];
  block_sums[t] = sum;
  barrier.wait(omp_get_num_threads());
  Index running = 0;
  for (int u = 0; u < t; ++u) running += block_sums[u];
  for (std::size_t i = begin; i < end; ++i) a[i] = running += a[i];
  barrier.wait(omp_get_num_threads());
}

// Called by every thread of a team (or alone): a stable counting sort of the
// items 0 .. count-1 by key[item] < keys: order[first[c] .. first[c + 1]) are
// the items of key c in ascending order (first has keys + 1 entries). Each
// thread counts and places its own block of items, and a key's slots go to
// the threads in block order, so the result is the serial sort's for any
// team (the parallel radix-sort pass: Zagha & Blelloch, Supercomputing '91).
// tally: threads x keys, block_sums: threads, both shared scratch.
void team_counting_sort(const Index* key, std::size_t count, std::size_t keys, Index* first, Index* order,
                        Index* tally, Index* block_sums, TeamBarrier& barrier) {
  const int t = omp_get_thread_num(), threads = omp_get_num_threads();
  Index* const mine = tally + static_cast<std::size_t>(t) * keys;
  std::fill(mine, mine + keys, Index(0));
  const auto [begin, end] = thread_share(count);
  for (std::size_t i = begin; i < end; ++i) ++mine[key[i]];
  barrier.wait(omp_get_num_threads());
  const auto [key_begin, key_end] = thread_share(keys);
  Index sum = 0;
  for (std::size_t c = key_begin; c < key_end; ++c)
    for (int u = 0; u < threads; ++u) sum += tally[static_cast<std::size_t>(u) * keys + c];
  block_sums[t] = sum;
  barrier.wait(omp_get_num_threads());
  Index running = 0;
  for (int u = 0; u < t; ++u) running += block_sums[u];
  for (std::size_t c = key_begin; c < key_end; ++c) {
    first[c] = running;
    for (int u = 0; u < threads; ++u) {  // tally := where thread u puts its first item of key c
      Index& k = tally[static_cast<std::size_t>(u) * keys + c];
      const Index items = k;
      k = running;
      running += items;
    }
  }
  if (t == threads - 1) first[keys] = running;
  barrier.wait(omp_get_num_threads());
  for (std::size_t i = begin; i < end; ++i) order[mine[key[i]]++] = static_cast<Index>(i);
  barrier.wait(omp_get_num_threads());
}

int team_for(bool parallel) { return parallel ? std::max(1, omp_get_max_threads()) : 1; }

}  // namespace

void ContactLists::check_build(const Particles& particles, const PeriodicBox& box, double skin) const {
  if (particles.size() >= std::size_t(0xffffffffu))
    throw std::length_error("contact lists: more particles than 32-bit indices can address");
  const double cutoff = 2.0 * particles.largest_radius() + skin;
  for (int k = 0; k < 3; ++k)
    if (box.periodic[k] && std::floor(box.length[k] / cutoff) < 3)
      throw std::invalid_argument("periodic box: L_" + std::string(1, char('x' + k)) + " = " +
                                  std::to_string(box.length[k]) +
                                  " m must be at least three cutoffs 3 (2 R_max + skin) = " +
                                  std::to_string(3 * cutoff) + " m (minimum image and the 27-cell stencil)");
}

void ContactLists::build(const Particles& particles, const std::vector<Wall>& walls, const PeriodicBox& box,
                         double skin, bool parallel) {
  check_build(particles, box, skin);
  TeamBarrier barrier;
#pragma omp parallel num_threads(team_for(parallel)) if (parallel)
  build_on_team(particles, walls, box, skin, barrier);
}

void ContactLists::build_on_team(const Particles& particles, const std::vector<Wall>& walls, const PeriodicBox& box,
                                 double skin, TeamBarrier& barrier) {
  const int threads = omp_get_num_threads();
  build_pairs(particles, box, skin, barrier);
  build_walls(particles, walls, skin, barrier);
  const std::size_t n = particles.size();
  if (omp_get_thread_num() == 0) {
    position_at_build_.resize(n);  // Vec3 is left uninitialised: the team writes it
    wall_point_at_build_.resize(walls.size());
    for (std::size_t w = 0; w < walls.size(); ++w) wall_point_at_build_[w] = walls[w].point;
  }
  barrier.wait(threads);
  const auto [begin, end] = thread_share(n);
  std::copy(particles.position.data() + begin, particles.position.data() + end, position_at_build_.data() + begin);
  barrier.wait(threads);  // every thread returns with the whole lists
}

// Every stage runs on the team, on fixed blocks (thread_share), so the lists
// are the same for any thread count: the cell fill and the transposed index
// are stable counting sorts (team_counting_sort), the row offsets running
// sums of the row sizes (team_running_sum), the candidate rows and the
// history merge per row. The new arrays are unconstructed until the thread
// owning a row writes it (UninitializedAllocator), and what the build
// replaces is released as soon as it is no longer read: the old transposed
// index before the build, the cell list before the new histories are
// allocated, the old rows before the new transposed index (peak memory:
// old and new rows with their states, 2 x 52 B per candidate for
// Hertz–Mindlin, plus the candidate buffers, 4 B).
void ContactLists::build_pairs(const Particles& P, const PeriodicBox& box_setting, double skin, TeamBarrier& barrier) {
  const int me = omp_get_thread_num(), threads = omp_get_num_threads();
  const auto sync = [&] { barrier.wait(threads); };
  BuildScratch& S = scratch_;
  const std::size_t n = P.size();
  // By value: the candidate loop below stores into its buffers, and through a
  // reference the box would be re-read after every store. FastBox: the same
  // minimum image with one test per component (periodic_box.h).
  const PeriodicBox box = box_setting;
  const FastBox fast_box(box);
  const double cutoff = 2.0 * P.largest_radius() + skin;
  const Vec3* const position = P.position.data();
  const double* const radius = P.radius.data();
  const bool had_rows = pair_offsets_.size() == n + 1;  // a previous build for these particles

  if (me == 0) {
    release(second_offsets_);  // rebuilt at the end from the new rows
    release(second_entries_);
    S.extent.assign(6 * static_cast<std::size_t>(threads), 0.0);
    S.block_sums.assign(static_cast<std::size_t>(threads), 0);
    S.new_offsets.resize(n + 1);
    S.cell_of.resize(n);
    S.members.resize(n);
  }
  // The particles' extent in the open directions: each thread's block, then
  // every thread combines the blocks (min and max: exact in any order).
  const auto [begin, end] = thread_share(n);
  {
    Vec3 a = Vec3::Constant(std::numeric_limits<double>::infinity()), b = -a;
    for (std::size_t i = begin; i < end; ++i) {
      a = a.cwiseMin(position[i]);
      b = b.cwiseMax(position[i]);
    }
    sync();  // S sized
    for (int k = 0; k < 3; ++k) {
      S.extent[6 * static_cast<std::size_t>(me) + k] = a[k];
      S.extent[6 * static_cast<std::size_t>(me) + 3 + k] = b[k];
    }
  }
  sync();
  // The grid (the same on every thread): cells at least one cutoff wide.
  // Periodic directions span [0, L) (check_build: at least three cells);
  // open ones the particles' extent.
  std::array<double, 3> lo{}, width{};
  std::array<long, 3> cells{1, 1, 1};
  for (int k = 0; k < 3; ++k) {
    double extent;
    if (box.periodic[k]) {
      lo[k] = 0;
      extent = box.length[k];
    } else {
      double a = std::numeric_limits<double>::infinity(), b = -a;
      for (int t = 0; t < threads; ++t) {
        a = std::min(a, S.extent[6 * static_cast<std::size_t>(t) + k]);
        b = std::max(b, S.extent[6 * static_cast<std::size_t>(t) + 3 + k]);
      }
      if (n == 0) a = b = 0;
      lo[k] = a;
      extent = std::max(b - a, cutoff);
    }
    cells[k] = std::max(1L, static_cast<long>(std::floor(extent / cutoff)));
    if (!box.periodic[k]) cells[k] = std::min(cells[k], 1024L);  // a stray particle must not explode the grid
    width[k] = extent / static_cast<double>(cells[k]);
  }
  const long n_cells = cells[0] * cells[1] * cells[2];
  // The cell list (scratch of this build): each particle's cell, the
  // particles of each cell in ascending order.
  if (me == 0) {
    S.cell_start.resize(static_cast<std::size_t>(n_cells) + 1);
    S.tally.resize(static_cast<std::size_t>(threads) * static_cast<std::size_t>(n_cells));
  }
  const auto coordinate = [&](double x, int k) {
    const long c = static_cast<long>((x - lo[k]) / width[k]);
    return std::clamp(c, 0L, cells[k] - 1);
  };
  for (std::size_t i = begin; i < end; ++i) {
    const Vec3& x = position[i];
    S.cell_of[i] =
        static_cast<Index>(coordinate(x.x(), 0) + cells[0] * (coordinate(x.y(), 1) + cells[1] * coordinate(x.z(), 2)));
  }
  sync();
  team_counting_sort(S.cell_of.data(), n, static_cast<std::size_t>(n_cells), S.cell_start.data(), S.members.data(),
                     S.tally.data(), S.block_sums.data(), barrier);

  // Pass 1: this thread's rows, sorted, into its buffer. The stencil (the
  // member ranges of the 27 cells around a cell, x-neighbours merged into
  // one range where they are consecutive) is made once per cell: the
  // particles are in cell order (Engine sorts them), so consecutive rows
  // mostly share it.
  std::vector<Index> mine;
  if (had_rows) mine.reserve(pair_offsets_[end] - pair_offsets_[begin] + (pair_offsets_[end] - pair_offsets_[begin]) / 8);
  std::array<std::pair<Index, Index>, 27> ranges;
  int n_ranges = 0;
  long stencil_cell = -1;
  const Index* const start = S.cell_start.data();
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t first = mine.size();
    const Vec3 xi = position[i];
    const double Ri = radius[i];
    const long c = S.cell_of[i];
    if (c != stencil_cell) {
      stencil_cell = c;
      n_ranges = 0;
      const long cx = c % cells[0], cy = (c / cells[0]) % cells[1], cz = c / (cells[0] * cells[1]);
      for (long dz = -1; dz <= 1; ++dz) {
        long z = cz + dz;
        if (box.periodic[2]) z = z < 0 ? z + cells[2] : (z >= cells[2] ? z - cells[2] : z);  // |dz| <= 1
        else if (z < 0 || z >= cells[2]) continue;
        for (long dy = -1; dy <= 1; ++dy) {
          long y = cy + dy;
          if (box.periodic[1]) y = y < 0 ? y + cells[1] : (y >= cells[1] ? y - cells[1] : y);
          else if (y < 0 || y >= cells[1]) continue;
          const long row = cells[0] * (y + cells[1] * z);
          if (cx >= 1 && cx + 1 < cells[0]) {  // cells cx-1, cx, cx+1 hold consecutive members
            ranges[n_ranges++] = {start[row + cx - 1], start[row + cx + 2]};
            continue;
          }
          for (long dx = -1; dx <= 1; ++dx) {
            long x = cx + dx;
            if (box.periodic[0]) x = x < 0 ? x + cells[0] : (x >= cells[0] ? x - cells[0] : x);
            else if (x < 0 || x >= cells[0]) continue;
            ranges[n_ranges++] = {start[row + x], start[row + x + 1]};
          }
        }
      }
    }
    for (int r = 0; r < n_ranges; ++r)
      for (Index m = ranges[r].first, m_end = ranges[r].second; m < m_end; ++m) {
        const Index j = S.members[m];
        if (j <= i) continue;
        const double reach = Ri + radius[j] + skin;
        if (fast_box.minimum_image(xi - position[j]).squaredNorm() < reach * reach) mine.push_back(j);
      }
    // A bonded contact stays a candidate however far it has opened: its
    // bond is the law's to break, not the list's to forget.
    if (had_rows)
      for (Index k = pair_offsets_[i]; k < pair_offsets_[i + 1]; ++k)
        if (pair_state_[k].bond == BondState::intact) mine.push_back(pair_partner_[k]);
    std::sort(mine.begin() + static_cast<long>(first), mine.end());
    mine.erase(std::unique(mine.begin() + static_cast<long>(first), mine.end()), mine.end());
    S.new_offsets[i + 1] = static_cast<Index>(mine.size() - first);
  }
  if (me == 0) S.new_offsets[0] = 0;
  team_running_sum(S.new_offsets.data() + 1, n, S.block_sums.data(), barrier);
  if (me == 0) {
    release(S.cell_of);  // the cell list is done with: give it back before the new histories
    release(S.cell_start);
    release(S.members);
    release(S.tally);
    S.new_partner.resize(S.new_offsets[n]);  // unconstructed: written row by row below
    S.new_state.resize(S.new_offsets[n]);
    if (branch_cache_) S.new_cache.resize(S.new_offsets[n]);
  }
  sync();
  // Pass 2: the same blocks, so this thread reads its buffer back in
  // order; then the history merge of each row.
  const Index* cursor = mine.data();
  for (std::size_t i = begin; i < end; ++i) {
    const Index b = S.new_offsets[i], e = S.new_offsets[i + 1];
    std::copy(cursor, cursor + (e - b), S.new_partner.data() + b);
    cursor += e - b;
    if (had_rows) {
      const Index ob = pair_offsets_[i], oe = pair_offsets_[i + 1];
      merge_row(pair_partner_.data() + ob, pair_state_.data() + ob, branch_cache_ ? pair_cache_.data() + ob : nullptr,
                oe - ob, S.new_partner.data() + b, S.new_state.data() + b,
                branch_cache_ ? S.new_cache.data() + b : nullptr, e - b);
    } else {
      for (Index k = b; k < e; ++k) ::new (static_cast<void*>(S.new_state.data() + k)) ContactState{};
      if (branch_cache_)
        for (Index k = b; k < e; ++k) ::new (static_cast<void*>(S.new_cache.data() + k)) ContactBranchCache{};
    }
  }
  sync();  // every row merged: the old rows are read no more
  if (me == 0) {
    pair_offsets_.swap(S.new_offsets);
    pair_partner_.swap(S.new_partner);
    pair_state_.swap(S.new_state);
    pair_cache_.swap(S.new_cache);
    release(S.new_offsets);  // the old rows
    release(S.new_partner);
    release(S.new_state);
    release(S.new_cache);
    // Transpose: the entries where each particle is the second body, in
    // ascending entry (= ascending first body: rows are stored in order).
    second_offsets_.resize(n + 1);
    second_entries_.resize(pair_partner_.size());
    S.tally.resize(static_cast<std::size_t>(threads) * n);
  }
  sync();
  team_counting_sort(pair_partner_.data(), pair_partner_.size(), n, second_offsets_.data(), second_entries_.data(),
                     S.tally.data(), S.block_sums.data(), barrier);
  if (me == 0) release(S.tally);  // the team is past the sort's last barrier: nobody reads it
}

void ContactLists::build_walls(const Particles& P, const std::vector<Wall>& walls, double skin, TeamBarrier& barrier) {
  const int me = omp_get_thread_num(), threads = omp_get_num_threads();
  BuildScratch& S = scratch_;
  const std::size_t n = P.size();
  const bool had_rows = wall_offsets_.size() == n + 1;
  const auto bonded = [&](std::size_t i, std::size_t w) {  // kept however far it opened (see build_pairs)
    if (!had_rows) return false;
    for (Index k = wall_offsets_[i]; k < wall_offsets_[i + 1]; ++k)
      if (wall_index_[k] == w) return wall_state_[k].bond == BondState::intact;
    return false;
  };
  const auto near = [&](std::size_t i, std::size_t w) {
    return walls[w].proximity(P.position[i]).distance < P.radius[i] + skin || bonded(i, w);
  };
  if (me == 0) S.new_offsets.resize(n + 1);
  barrier.wait(threads);
  const auto [begin, end] = thread_share(n);
  for (std::size_t i = begin; i < end; ++i) {
    Index count = 0;
    for (std::size_t w = 0; w < walls.size(); ++w) count += near(i, w) ? 1 : 0;
    S.new_offsets[i + 1] = count;
  }
  if (me == 0) S.new_offsets[0] = 0;
  team_running_sum(S.new_offsets.data() + 1, n, S.block_sums.data(), barrier);
  if (me == 0) {
    S.new_partner.resize(S.new_offsets[n]);  // the walls' indices, unconstructed: written row by row below
    S.new_state.resize(S.new_offsets[n]);
    if (branch_cache_) S.new_cache.resize(S.new_offsets[n]);
  }
  barrier.wait(threads);
  for (std::size_t i = begin; i < end; ++i) {
    const Index b = S.new_offsets[i];
    Index e = b;
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (near(i, w)) S.new_partner[e++] = static_cast<Index>(w);
    const Index ob = had_rows ? wall_offsets_[i] : 0, oe = had_rows ? wall_offsets_[i + 1] : 0;
    merge_row(wall_index_.data() + ob, wall_state_.data() + ob, branch_cache_ ? wall_cache_.data() + ob : nullptr,
              oe - ob, S.new_partner.data() + b, S.new_state.data() + b,
              branch_cache_ ? S.new_cache.data() + b : nullptr, e - b);
  }
  barrier.wait(threads);
  if (me == 0) {
    wall_offsets_.swap(S.new_offsets);
    wall_index_.swap(S.new_partner);
    wall_state_.swap(S.new_state);
    wall_cache_.swap(S.new_cache);
    S = BuildScratch{};  // the old wall rows and the rest of the scratch
  }
}

double ContactLists::largest_particle_displacement(const Particles& P, const PeriodicBox& box, bool parallel) const {
  if (position_at_build_.size() != P.size()) return std::numeric_limits<double>::infinity();
  double largest = 0;
  const std::size_t n = P.size();
#pragma omp parallel for schedule(static) reduction(max : largest) if (parallel)
  for (std::size_t i = 0; i < n; ++i)
    largest = std::max(largest, box.minimum_image(P.position[i] - position_at_build_[i]).squaredNorm());
  return std::sqrt(largest);
}

double ContactLists::largest_wall_displacement(const std::vector<Wall>& walls) const {
  if (wall_point_at_build_.size() != walls.size()) return std::numeric_limits<double>::infinity();
  double largest = 0;
  for (std::size_t w = 0; w < walls.size(); ++w)
    largest = std::max(largest, (walls[w].point - wall_point_at_build_[w]).norm());
  return largest;
}

long ContactLists::find_pair(std::size_t i, std::size_t j) const {
  if (i > j) std::swap(i, j);
  if (i + 1 >= pair_offsets_.size()) return -1;
  const auto b = pair_partner_.begin() + pair_offsets_[i], e = pair_partner_.begin() + pair_offsets_[i + 1];
  const auto it = std::lower_bound(b, e, static_cast<Index>(j));
  return (it != e && *it == j) ? static_cast<long>(it - pair_partner_.begin()) : -1;
}

long ContactLists::find_wall(std::size_t i, std::size_t wall) const {
  if (i + 1 >= wall_offsets_.size()) return -1;
  for (Index k = wall_offsets_[i]; k < wall_offsets_[i + 1]; ++k)
    if (wall_index_[k] == wall) return k;
  return -1;
}

std::size_t ContactLists::memory_bytes() const {
  return bytes(pair_offsets_) + bytes(pair_partner_) + bytes(pair_state_) + bytes(pair_cache_) +
         bytes(second_offsets_) + bytes(second_entries_) + bytes(wall_offsets_) + bytes(wall_index_) +
         bytes(wall_state_) + bytes(wall_cache_) +
         bytes(position_at_build_) + bytes(wall_point_at_build_);
}

namespace {
void put_history(binary::Writer& out, const ContactHistory& h) {
  out.put(h.h_max);
  out.put(h.tangential_force);
  out.put(h.tangential_stiffness);
  out.put(h.bond);
  const UnloadingBranch& U = h.unloading;
  for (const double x : {U.h_max, U.residual_approach, U.force_max, U.contact_radius_max, U.force_exponent,
                         U.radius_exponent})
    out.put(x);
  const BondEnvelope& B = h.bond_envelope;
  for (const double x : {B.pull_off_force, B.stiffness, B.failure_opening, B.tangential_strength}) out.put(x);
  out.put(h.bond_opening_max);
}
void get_history(binary::Reader& in, ContactHistory& h) {
  in.get(h.h_max);
  in.get(h.tangential_force);
  in.get(h.tangential_stiffness);
  in.get(h.bond);
  UnloadingBranch& U = h.unloading;
  for (double* x : {&U.h_max, &U.residual_approach, &U.force_max, &U.contact_radius_max, &U.force_exponent,
                    &U.radius_exponent})
    in.get(*x);
  BondEnvelope& B = h.bond_envelope;
  for (double* x : {&B.pull_off_force, &B.stiffness, &B.failure_opening, &B.tangential_strength}) in.get(*x);
  in.get(h.bond_opening_max);
}
// The on-disk format is the whole ContactHistory per entry whatever the
// storage (a list without branch caches writes their defaults), so a
// checkpoint does not depend on it.
void put_histories(binary::Writer& out, const UninitializedVector<ContactState>& state,
                   const UninitializedVector<ContactBranchCache>& cache) {
  out.put(static_cast<std::uint64_t>(state.size()));
  for (std::size_t k = 0; k < state.size(); ++k)
    put_history(out, join_history(state[k], cache.empty() ? nullptr : &cache[k]));
}
void get_histories(binary::Reader& in, UninitializedVector<ContactState>& state,
                   UninitializedVector<ContactBranchCache>& cache,
                   bool keep_cache) {
  const auto n = in.get<std::uint64_t>();
  if (n > (std::uint64_t(1) << 36)) in.fail("holds an implausible number of contacts");
  state.assign(n, ContactState{});
  cache.assign(keep_cache ? n : 0, ContactBranchCache{});
  ContactHistory h;
  for (std::size_t k = 0; k < n; ++k) {
    get_history(in, h);
    split_history(h, state[k], keep_cache ? &cache[k] : nullptr);
  }
}
// Index arrays in the format of Writer::put(std::vector) (size, then items).
void put_indices(binary::Writer& out, const UninitializedVector<Index>& v) {
  out.put(std::vector<Index>(v.begin(), v.end()));
}
void get_indices(binary::Reader& in, UninitializedVector<Index>& v) {
  std::vector<Index> read;
  in.get(read);
  v.assign(read.begin(), read.end());
}
}  // namespace

void ContactLists::save(binary::Writer& out) const {
  put_indices(out, pair_offsets_);
  put_indices(out, pair_partner_);
  put_histories(out, pair_state_, pair_cache_);
  put_indices(out, second_offsets_);
  put_indices(out, second_entries_);
  put_indices(out, wall_offsets_);
  put_indices(out, wall_index_);
  put_histories(out, wall_state_, wall_cache_);
  out.put(position_at_build_);
  out.put(wall_point_at_build_);
}

void ContactLists::load(binary::Reader& in) {
  get_indices(in, pair_offsets_);
  get_indices(in, pair_partner_);
  get_histories(in, pair_state_, pair_cache_, branch_cache_);
  get_indices(in, second_offsets_);
  get_indices(in, second_entries_);
  get_indices(in, wall_offsets_);
  get_indices(in, wall_index_);
  get_histories(in, wall_state_, wall_cache_, branch_cache_);
  in.get(position_at_build_);
  in.get(wall_point_at_build_);
  const std::size_t n = position_at_build_.size();
  if (pair_offsets_.size() != n + 1 || second_offsets_.size() != n + 1 || wall_offsets_.size() != n + 1 ||
      pair_state_.size() != pair_partner_.size() || wall_state_.size() != wall_index_.size() ||
      pair_offsets_.back() != pair_partner_.size() || wall_offsets_.back() != wall_index_.size())
    in.fail("has inconsistent contact lists");
}

void ContactLists::drop_particles(const std::vector<long>& new_index, std::size_t kept) {
  IndexVector offsets(kept + 1, 0), partners;
  UninitializedVector<ContactState> states;
  UninitializedVector<ContactBranchCache> caches;
  std::vector<Vec3> at_build(kept);
  // Rows stay sorted: the renumbering keeps the order of the kept granules.
  for (std::size_t i = 0; i + 1 < pair_offsets_.size(); ++i) {
    if (new_index[i] < 0) continue;
    const auto ni = static_cast<std::size_t>(new_index[i]);
    at_build[ni] = position_at_build_[i];
    for (Index k = pair_offsets_[i]; k < pair_offsets_[i + 1]; ++k) {
      const long nj = new_index[pair_partner_[k]];
      if (nj < 0) continue;
      partners.push_back(static_cast<Index>(nj));
      states.push_back(pair_state_[k]);
      if (branch_cache_) caches.push_back(pair_cache_[k]);
    }
    offsets[ni + 1] = static_cast<Index>(partners.size());
  }
  for (std::size_t i = 0; i < kept; ++i) offsets[i + 1] = std::max(offsets[i + 1], offsets[i]);
  pair_offsets_.swap(offsets);
  pair_partner_.swap(partners);
  pair_state_.swap(states);
  pair_cache_.swap(caches);
  position_at_build_.swap(at_build);
  second_offsets_.assign(1, 0);
  second_entries_.clear();
  forget_walls();
}

void ContactLists::forget_walls() {
  wall_offsets_.assign(1, 0);
  wall_index_.clear();
  wall_state_.clear();
  wall_cache_.clear();
  wall_point_at_build_.clear();
}

}  // namespace greenbody::dem
