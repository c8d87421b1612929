#include "dem/engine/engine.h"

#include "dem/engine/binary_io.h"
#include "dem/engine/dissipative_normal.h"
#include "dem/engine/hertz_mindlin_batch.h"

#include <Eigen/Geometry>  // cross products

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <type_traits>

namespace greenbody::dem {

namespace {

template <class T, class A>
std::size_t bytes(const std::vector<T, A>& v) {
  return v.capacity() * sizeof(T);
}

// The kinematics of one contact (sign conventions in engine.h). Body 2 is a
// particle (arm_2 > 0) or a wall (arm_2 = 0, omega_2 = 0).
inline ContactKinematics contact_kinematics(double approach, const Vec3& normal, const Vec3& relative_velocity,
                                            double arm_1, const Vec3& omega_1, double arm_2, const Vec3& omega_2,
                                            double interval) {
  ContactKinematics k;
  k.approach = approach;
  k.normal = normal;
  const Vec3 v_contact = relative_velocity - (arm_1 * omega_1 + arm_2 * omega_2).cross(normal);
  const double v_normal = v_contact.dot(normal);
  k.approach_rate = -v_normal;
  k.tangential_velocity = v_contact - v_normal * normal;
  k.tangential_increment = interval * k.tangential_velocity;
  return k;
}

// A contact whose bodies are apart and that holds no bond: the law would
// return "separated" and clear the tangential spring; do that without calling
// it. Once the gap exceeds the skin the contact is forgotten altogether (see
// engine.h: this keeps results independent of when the lists are rebuilt).
inline void release(ContactState& state, ContactBranchCache* cache, bool beyond_skin) {
  if (beyond_skin) {
    // A non-default branch cache implies h_max != 0 (it is made when h_max grows).
    if (state.h_max != 0 || state.bond != BondState::none || state.tangential_stiffness != 0) {
      state = ContactState{};
      if (cache) *cache = ContactBranchCache{};
    }
  } else if (state.tangential_stiffness != 0) {
    state.tangential_force.setZero();
    state.tangential_stiffness = 0;
  }
}

// The same for a list entry whose force slot may still hold the last
// touching evaluation's force: cleared on the transition only (the sums add
// every slot unconditionally).
inline void release_entry(ContactState& state, ContactBranchCache* cache, PairForce& slot, std::uint8_t& touching,
                          bool beyond_skin) {
  release(state, cache, beyond_skin);
  if (touching) {
    slot = PairForce{};
    touching = 0;
  }
}

// R* and m* of the pairs of one row (ContactPair::particles' arithmetic,
// so the same bits), recomputed only when the partner's radius or mass is not
// the last partner's: a monodisperse row (the benchmark) divides twice per
// row instead of twice per touching contact.
struct RowPairConstants {
  RowPairConstants(double R, double m) : R_i(R), m_i(m) {}
  void set_partner(double R, double m) {
    if (R == R_j && m == m_j) return;
    R_j = R;
    m_j = m;
    effective_radius = R_i * R_j / (R_i + R_j);
    effective_mass = m_i * m_j / (m_i + m_j);
  }
  double R_i, m_i;
  double R_j = std::numeric_limits<double>::quiet_NaN(), m_j = std::numeric_limits<double>::quiet_NaN();
  double effective_radius = 0, effective_mass = 0;
};

// A fractured granule's contact: the force (normal and tangential together)
// scaled down onto the cap; the law's history goes on as before.
inline void cap_force(ContactResponse& r, double cap) {
  if (!(cap < std::numeric_limits<double>::infinity())) return;
  const double magnitude2 = r.normal_force * r.normal_force + r.tangential_force.squaredNorm();
  if (magnitude2 > cap * cap) {
    const double scale = cap / std::sqrt(magnitude2);
    r.normal_force *= scale;
    r.tangential_force *= scale;
  }
}

}  // namespace

Engine::Engine(ContactLaw law, Particles particles, std::vector<Wall> walls, EngineSettings settings)
    : law_(std::move(law)),
      particles_(std::move(particles)),
      walls_(std::move(walls)),
      settings_(settings),
      team_policy_(settings.team_policy) {
  lists_.set_branch_cache(
      law_.visit([](const auto& normal) { return keeps_branch_cache<std::decay_t<decltype(normal)>>(); }));
  if (!(settings_.skin > 0)) throw std::invalid_argument("engine: the Verlet skin must be positive");
  for (int k = 0; k < 3; ++k)
    if (settings_.box.periodic[k] && !(settings_.box.length[k] > 0))
      throw std::invalid_argument("engine: a periodic direction needs a positive box length");
}

void Engine::setup() {
  limits_ = dem::time_step_limits(law_, particles_, settings_.stiffness_approach_over_radius);
  check_time_step(settings_.time_step, limits_, settings_.rayleigh_fraction_limit);
  for (auto& x : particles_.position) {
    for (int k = 0; k < 3; ++k)
      if (settings_.box.periodic[k]) x[k] -= settings_.box.length[k] * std::floor(x[k] / settings_.box.length[k]);
  }
  if (settings_.sort_particles && original_index_.empty()) sort_particles();
  rebuild_lists();
  compute_forces(0.0);
  ready_ = true;
}

void Engine::sort_particles() {
  Particles& P = particles_;
  const std::size_t n = P.size();
  if (n == 0) return;
  // Cells one cutoff wide, numbered x fastest: the order of the cell list.
  const double width = 2.0 * P.largest_radius() + settings_.skin;
  Vec3 lo = P.position[0], hi = P.position[0];
  for (const Vec3& x : P.position) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  std::array<std::uint64_t, 3> cells{};
  for (int k = 0; k < 3; ++k) cells[k] = static_cast<std::uint64_t>((hi[k] - lo[k]) / width) + 1;
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<std::uint64_t, 3> c{};
    for (int k = 0; k < 3; ++k) c[k] = static_cast<std::uint64_t>((P.position[i][k] - lo[k]) / width);
    key[i] = c[0] + cells[0] * (c[1] + cells[1] * c[2]);
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  const auto permute = [&](auto& v) {
    auto copy = v;
    for (std::size_t i = 0; i < n; ++i) v[i] = copy[order[i]];
  };
  permute(P.position);
  permute(P.velocity);
  permute(P.angular_velocity);
  permute(P.force);
  permute(P.torque);
  permute(P.radius);
  permute(P.mass);
  permute(P.inverse_mass);
  permute(P.inverse_inertia);
  original_index_ = std::move(order);
}

void Engine::rebuild_lists() {
  lists_.check_build(particles_, settings_.box, settings_.skin);
  const int team = team_size();
#pragma omp parallel num_threads(team) if (team > 1)
  rebuild_on_team();
}

void Engine::rebuild_on_team() {
  const int me = omp_get_thread_num(), threads = omp_get_num_threads();
  // The contact slots are rewritten for the new entries anyway: give them
  // back first, so that they do not add to the build's peak memory (old and
  // new lists coexist during the build; issue 6, <= 1 KB per particle).
  if (me == 0) {
    decltype(pair_forces_)().swap(pair_forces_);
    decltype(pair_touching_)().swap(pair_touching_);
    decltype(wall_forces_)().swap(wall_forces_);
  }
  lists_.build_on_team(particles_, walls_, settings_.box, settings_.skin, barrier_);  // its first wait orders the swaps
  // The entries changed: every slot starts empty (the force loop writes the
  // touching ones and clears a slot only when its contact opens). Cleared by
  // the team (the storage is unconstructed): no serial pass pages them in.
  const std::size_t pairs = lists_.pair_entries(), wall_entries = lists_.wall_entries();
  if (me == 0) {
    pair_forces_.resize(pairs);
    pair_touching_.resize(pairs);
    wall_forces_.resize(wall_entries);
  }
  barrier_.wait(threads);
  PairForce* const slots = pair_forces_.data();
  std::uint8_t* const touching = pair_touching_.data();
  WallForce* const wall_slots = wall_forces_.data();
  const auto [begin, end] = thread_share(pairs);
  for (std::size_t k = begin; k < end; ++k) ::new (static_cast<void*>(slots + k)) PairForce{};
  std::fill(touching + begin, touching + end, std::uint8_t(0));
  const auto [wall_begin, wall_end] = thread_share(wall_entries);
  for (std::size_t q = wall_begin; q < wall_end; ++q) ::new (static_cast<void*>(wall_slots + q)) WallForce{};
  if (me == 0) {
    cut_rows(threads);
    ++rebuilds_;
  }
  barrier_.wait(threads);  // every slot cleared, the new blocks cut
}

int Engine::team_size() const {
  if (!team_pays()) return 1;
  const int requested = omp_get_max_threads();
  return settings_.adaptive_team ? team_policy_.team(requested) : requested;
}

// Blocks of consecutive particles with about equal work, as measured: a
// particle costs its pair row (forces; its contacts as body 2 are mostly
// summed there too) and its walls, plus a fixed share for its own kick,
// drift and sum, and each thread's share of that follows its busy time.
// (Weighing the row's touching contacts twice more, from the carried
// histories, gave no measurable change on 2 threads: 1.59x vs 1.47-1.68x,
// session 9.)
void Engine::cut_rows(int threads) {
  const std::size_t n = particles_.size();
  const auto work_before = [&](std::size_t i) {  // work of particles [0, i)
    return static_cast<double>(lists_.pair_begin(i)) + static_cast<double>(lists_.wall_begin(i)) +
           2.0 * static_cast<double>(i);
  };
  const bool listed = lists_.built_for(n, walls_.size()) && lists_.transposed();
  const auto team = static_cast<std::size_t>(threads);
  // The model misses what differs between blocks (touching contacts, the
  // cross-block sums of the later blocks, the master's serial totals), so
  // each thread's share of it follows the time it was busy since the last
  // cut: share / seconds is its speed on this work, and the new shares move
  // towards the speeds' fractions. Any cut gives the same results.
  if (work_share_.size() != team || busy_seconds_.size() != 8 * team) {
    work_share_.assign(team, 1.0 / threads);
  } else {
    double speeds = 0;
    bool timed = true;
    for (std::size_t t = 0; t < team; ++t) {
      timed = timed && busy_seconds_[8 * t] > 0;
      speeds += work_share_[t] / busy_seconds_[8 * t];
    }
    if (timed) {
      // Halfway to the speeds' fractions, each held within half and 1.5
      // times an equal share before the shares are scaled to sum 1 (a
      // thread descheduled for a while loses rows, not all of them).
      double sum = 0;
      for (std::size_t t = 0; t < team; ++t) {
        const double share = 0.5 * work_share_[t] + 0.5 * (work_share_[t] / busy_seconds_[8 * t]) / speeds;
        work_share_[t] = std::clamp(share, 0.5 / threads, 1.5 / threads);
        sum += work_share_[t];
      }
      for (double& share : work_share_) share /= sum;
    }
  }
  busy_seconds_.assign(8 * team, 0.0);
  rows_of_thread_.assign(team + 1, n);
  rows_of_thread_[0] = 0;
  const double total = listed ? work_before(n) : static_cast<double>(n);
  std::size_t i = 0;
  double before = 0;
  for (std::size_t t = 1; t < team; ++t) {
    // The first particle with the shares of threads [0, t) of the work before
    // it (work_before rises strictly: a bisection, not a pass over the rows).
    before += work_share_[t - 1];
    const double target = total * before;
    std::size_t past = n;
    while (i < past) {
      const std::size_t mid = i + (past - i) / 2;
      if ((listed ? work_before(mid) : static_cast<double>(mid)) < target) i = mid + 1;
      else past = mid;
    }
    rows_of_thread_[t] = i;
  }
  largest_step_.assign(8 * team, 0.0);
}

std::pair<std::size_t, std::size_t> Engine::my_rows() const {
  const auto t = static_cast<std::size_t>(omp_get_thread_num());
  const auto threads = static_cast<std::size_t>(omp_get_num_threads());
  if (rows_of_thread_.size() == threads + 1) return {rows_of_thread_[t], rows_of_thread_[t + 1]};
  const std::size_t n = particles_.size();  // a team of another size: equal blocks
  return {n * t / threads, n * (t + 1) / threads};
}

bool Engine::lists_outdated(double d_p) const {
  if (!lists_.built_for(particles_.size(), walls_.size())) return true;
  // Two particles closing on each other each by d_p, or a particle and a wall
  // by d_p + d_w, may have crossed the skin (the Verlet criterion).
  const double d_w = lists_.largest_wall_displacement(walls_);
  return 2.0 * d_p > settings_.skin || d_p + d_w > settings_.skin;
}

void Engine::step() { run(1); }

void Engine::run(long steps) {
  if (!ready_) setup();
  using clock = std::chrono::steady_clock;
  const auto seconds_since = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };
  while (steps > 0) {
    // A segment: steps on one team size, the adaptive policy's unit of
    // measurement (team_policy.h: short while it measures a size, else up to
    // its next probe).
    const auto segment_start = clock::now();
    const int team = team_size();
    const bool adaptive = settings_.adaptive_team && team_pays();
    long piece = steps;
    if (adaptive) {
      const double work = team_policy_.piece_work(omp_get_max_threads());
      const double n = static_cast<double>(std::max<std::size_t>(1, particles_.size()));
      if (work < static_cast<double>(steps) * n) piece = std::max(1L, static_cast<long>(work / n));
    }
    team_steps(piece);
    const long done = piece;
    steps -= done;
    if (steps_on_team_.size() <= static_cast<std::size_t>(team)) steps_on_team_.resize(team + 1, 0);
    steps_on_team_[team] += done;
    if (adaptive)
      team_policy_.record(omp_get_max_threads(), team,
                          static_cast<double>(done) * static_cast<double>(particles_.size()),
                          seconds_since(segment_start));
  }
}

void Engine::team_steps(long steps) {
  using clock = std::chrono::steady_clock;
  const auto seconds_since = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };
  auto t0 = clock::now();
  const double dt = settings_.time_step, half = 0.5 * dt;
  Particles& P = particles_;
  const std::size_t n = P.size();
  const FastBox box(settings_.box);
  const int team = team_size();
  if (rows_of_thread_.size() != static_cast<std::size_t>(team) + 1 || rows_of_thread_.back() != particles_.size())
    cut_rows(team);  // a new team size, or another system (restored, resized)
  Vec3* const x = P.position.data();
  Vec3* const v = P.velocity.data();
  Vec3* const w = P.angular_velocity.data();
  const Vec3* const F = P.force.data();
  const Vec3* const T = P.torque.data();
  const double* const inv_m = P.inverse_mass.data();
  const double* const inv_I = P.inverse_inertia.data();
  if (settings_.track_slip_energy) slip_rows_.assign(2 * n, 0.0);
  lists_.check_build(P, settings_.box, settings_.skin);  // what a rebuild inside the team cannot throw
  // The walls move on the master, after its own wall totals of the last
  // step (which the servo reads), before the barrier that ends the drift.
  const auto move_walls = [&] {
    for (Wall& wall : walls_) {
      wall.servo();  // force control: velocity from the last evaluation's force error
      wall.advance(dt);
    }
  };
  // One particle's opening half kick and drift, and how far it got from
  // where the lists were built (x_built null: not built yet).
  // Captured by value: by reference, every pointer was reloaded after each
  // store through another (they might alias), ~10 % of the step.
  const auto kick_drift = [x, v, w, F, T, inv_m, inv_I, half, dt, box](std::size_t i, double& largest_d2,
                                                                     const Vec3* x_built) {
    const Vec3 v_i = v[i] + (half * inv_m[i]) * F[i];
    v[i] = v_i;
    w[i] += (half * inv_I[i]) * T[i];
    Vec3 x_i = x[i] + dt * v_i;
    box.wrap(x_i);
    x[i] = x_i;
    if (x_built) largest_d2 = std::max(largest_d2, box.minimum_image(x_i - x_built[i]).squaredNorm());
  };
  law_.visit([&](const auto& normal) {
#pragma omp parallel num_threads(team) if (team > 1)
    {
      std::size_t begin, end;
      std::tie(begin, end) = my_rows();
      const int threads = omp_get_num_threads();
      const int me = omp_get_thread_num();
      const Vec3* x_built = lists_.built_for(n, walls_.size()) ? lists_.position_at_build_data() : nullptr;
      // This thread's busy time for cut_rows: from leaving a wait to the next.
      auto busy_from = clock::now();
      const auto wait = [&] {
        busy_seconds_[8 * static_cast<std::size_t>(me)] += seconds_since(busy_from);
        barrier_.wait(threads);
        busy_from = clock::now();
      };
      for (long s = 0; s < steps; ++s) {
        {  // the drift, and whether the lists must be rebuilt
          if (s == 0) {  // later steps' kick and drift are fused into the step before's sums
            if (me == 0) move_walls();
            double largest_d2 = 0;
            for (std::size_t i = begin; i < end; ++i) kick_drift(i, largest_d2, x_built);
            largest_step_[8 * static_cast<std::size_t>(me)] = largest_d2;
          }
          wait();
          // Every thread takes the same decision from the same numbers (no
          // second barrier to hand it round). A thread rewrites its maximum
          // only after the next barrier, when every thread has decided.
          double d2 = 0;
          for (int t = 0; t < threads; ++t) d2 = std::max(d2, largest_step_[8 * static_cast<std::size_t>(t)]);
          const bool rebuild = lists_outdated(std::sqrt(d2));
          if (me == 0) {
            phase_seconds_.drift += seconds_since(t0);
            t0 = clock::now();
          }
          if (rebuild) {
            // On the team (no fork, no libgomp barrier): new lists, slots and blocks.
            rebuild_on_team();  // cuts new blocks and restarts the busy times
            std::tie(begin, end) = my_rows();
            x_built = lists_.position_at_build_data();
            busy_from = clock::now();
            if (me == 0) {
              phase_seconds_.rebuild += seconds_since(t0);
              t0 = clock::now();
            }
          }
        }
        contact_forces(normal, dt, begin, end);
        wait();
        const bool next = s + 1 < steps;
        if (me == 0) {
          // The step's totals while the team sums: they read the slots only.
          phase_seconds_.forces += seconds_since(t0);
          finish_evaluation();
          if (!slip_rows_.empty()) std::fill(slip_rows_.begin(), slip_rows_.end(), 0.0);  // the next step's rows
          time_ += dt;
          ++steps_;
          if (next) move_walls();
          t0 = clock::now();
        }
        if (next) {
          // The closing kick of this step and the opening kick and drift of
          // the next in one pass over the block (the same operations per
          // particle in the same order as two passes: the same bits).
          double largest_d2 = 0;
          sum_forces(half, begin, end, [&](std::size_t i) { kick_drift(i, largest_d2, x_built); });
          largest_step_[8 * static_cast<std::size_t>(me)] = largest_d2;
        } else {
          sum_forces(half, begin, end, [](std::size_t) {});
        }
        if (me == 0) {
          phase_seconds_.reduction += seconds_since(t0);
          t0 = clock::now();
        }
      }
      busy_seconds_[8 * static_cast<std::size_t>(me)] += seconds_since(busy_from);  // the last sums
    }
  });
}

void Engine::compute_forces(double interval) { evaluate(interval, 0.0); }

void Engine::evaluate(double interval, double kick) {
  if (!lists_.built_for(particles_.size(), walls_.size())) rebuild_lists();
  // The law's family is resolved here, once per evaluation; the loops below
  // are compiled for it (no dispatch per contact).
  using clock = std::chrono::steady_clock;
  const auto seconds_since = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };
  auto t0 = clock::now();
  const int team = team_size();
  if (rows_of_thread_.size() != static_cast<std::size_t>(team) + 1 || rows_of_thread_.back() != particles_.size())
    cut_rows(team);  // a new team size, or another system (restored, resized)
  if (settings_.track_slip_energy) slip_rows_.assign(2 * particles_.size(), 0.0);
  law_.visit([&](const auto& normal) {
#pragma omp parallel num_threads(team) if (team > 1)
    {
      const auto [begin, end] = my_rows();
      contact_forces(normal, interval, begin, end);
      barrier_.wait(omp_get_num_threads());
#pragma omp master
      {
        phase_seconds_.forces += seconds_since(t0);
        t0 = clock::now();
      }
      sum_forces(kick, begin, end, [](std::size_t) {});
    }
  });
  phase_seconds_.reduction += seconds_since(t0);
  finish_evaluation();
}

// The totals over all particles, on one thread in a fixed order (the same
// bits for any team): the slip energy (the rows of the particles, then their
// walls) and each wall's force.
void Engine::finish_evaluation() {
  const auto t0 = std::chrono::steady_clock::now();
  for (const double e : slip_rows_) slip_energy_ += e;
  for (Wall& w : walls_) w.force.setZero();
  // The wall entries are stored row after row: their order is the particles'.
  Wall* const walls = walls_.data();
  const WallForce* const slots = wall_forces_.data();
  const std::size_t entries = lists_.wall_entries();
  for (ContactLists::Index q = 0; q < entries; ++q) walls[lists_.wall_of(q)].force -= slots[q].force;
  phase_seconds_.walls += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// The raw arrays of the batched rows (see contact_forces), in one struct.
struct PairRowArrays {
  const Vec3 *x, *v, *w;
  const double *radius, *mass, *cap;
  Vec3 *force, *torque;
  const ContactLists::Index *offsets, *partner;
  ContactState* states;
  ContactBranchCache* caches;  // null for a family without the branch cache
  PairForce* slots;
  std::uint8_t* touching;
};

// Hertz–Mindlin in batched_pair_rows: the history is h_max and the spring,
// the whole law is the kernel (hertz_mindlin_batch.h).
struct HertzMindlinRows {
  static constexpr bool can_bond = false;
  batch::HertzMindlinConstants constants;
  batch::HertzMindlinBatch batch;

  void gather(std::size_t c, const ContactState& state) {
    batch.h_max[c] = state.h_max;
    batch.ftx[c] = state.tangential_force.x();
    batch.fty[c] = state.tangential_force.y();
    batch.ftz[c] = state.tangential_force.z();
    batch.k_t[c] = state.tangential_stiffness;
  }
  void evaluate(const PairRowArrays&) { batch::evaluate(constants, batch); }
  void write_back(std::size_t c, ContactState& state) {
    state.h_max = batch.h_max[c];
    state.tangential_force = Vec3(batch.ftx[c], batch.fty[c], batch.ftz[c]);
    state.tangential_stiffness = batch.k_t[c];
  }
};

// The elastic–plastic families (dissipative tangential rule, bonds) in
// batched_pair_rows: the normal branch contact by contact (normal_update and
// the damping stiffness evaluate_with picks), its history written back at
// once; the rest in the kernel (dissipative_batch.h), whose spring and bond
// failure write_back stores.
template <class Normal>
struct DissipativeRows {
  static constexpr bool can_bond = true;
  const Normal& normal;
  bool bonding;  // EngineSettings::particle_bonding
  batch::DissipativeConstants constants;
  batch::DissipativeBatch batch;
  long breaks = 0;

  void gather(std::size_t c, const ContactState& state) {
    batch.ftx[c] = state.tangential_force.x();
    batch.fty[c] = state.tangential_force.y();
    batch.ftz[c] = state.tangential_force.z();
    batch.k_t[c] = state.tangential_stiffness;
  }
  void evaluate(const PairRowArrays& a) {
    batch::DissipativeBatch& b = batch;
    for (std::size_t c = 0; c < b.count; ++c) {
      const ContactLists::Index k = b.entry[c];
      const std::size_t i = b.row[c], j = b.partner[c];
      ContactState& state = a.states[k];
      ContactBranchCache& cache = a.caches[k];
      // contact_forces' pair, h and evaluate_contact, up to the tangential rule
      const ContactPair pair{b.effective_radius[c], b.effective_mass[c], constants.friction,
                             bonding && (!a.cap || (a.cap[i] == kNoCap && a.cap[j] == kNoCap))};
      const double h = b.reach[c] - std::sqrt(b.r2[c]);
      ContactHistory history = join_history(state, &cache);
      breaks += batch::normal_branch_into(normal, pair, h, constants.damping > 0, history, b, c);
      const bool cache_changed = history.h_max != state.h_max || history.bond_opening_max != cache.bond_opening_max;
      split_history(history, state, cache_changed ? &cache : nullptr);
    }
    batch::evaluate(constants, b);
  }
  void write_back(std::size_t c, ContactState& state) {
    state.tangential_force = Vec3(batch.ftx[c], batch.fty[c], batch.ftz[c]);
    state.tangential_stiffness = batch.k_t[c];
    if (batch.bond_broke[c] != 0) {
      state.bond = BondState::broken;
      ++breaks;
    }
  }
  static constexpr double kNoCap = std::numeric_limits<double>::infinity();
};

}  // namespace

// contact_forces' pair rows in batches (Rows: HertzMindlinRows or
// DissipativeRows): the rows are scanned as in the scalar loop (open entries
// released there), the touching contacts gathered into the batch and
// evaluated 2 to 8 at a time; then, in the order they were met, each result
// goes to its history, its slot and its row's sums. The same operations on
// every contact and the same order of every sum: the scalar loop's bits.
template <class Rows>
void Engine::batched_pair_rows(Rows& rows, std::size_t begin, std::size_t end) {
  const FastBox box(settings_.box);
  const double skin = settings_.skin;
  const Vec3 g = settings_.gravity;
  const PairRowArrays a{particles_.position.data(),
                        particles_.velocity.data(),
                        particles_.angular_velocity.data(),
                        particles_.radius.data(),
                        particles_.mass.data(),
                        force_cap_.empty() ? nullptr : force_cap_.data(),
                        particles_.force.data(),
                        particles_.torque.data(),
                        &lists_.pair_begin_ref(),
                        lists_.partner_data(),
                        lists_.pair_state_data(),
                        Rows::can_bond ? lists_.pair_cache_data() : nullptr,
                        pair_forces_.data(),
                        pair_touching_.data()};
  auto& b = rows.batch;
  const auto flush = [&] {
    if (b.count == 0) return;
    rows.evaluate(a);
    for (std::size_t c = 0; c < b.count; ++c) {
      const ContactLists::Index k = b.entry[c];
      const std::size_t i = b.row[c];
      rows.write_back(c, a.states[k]);
      const Vec3 force(b.fx[c], b.fy[c], b.fz[c]);
      const Vec3 second_torque(b.t2x[c], b.t2y[c], b.t2z[c]);
      a.slots[k].force = force;
      a.slots[k].second_torque = second_torque;
      a.touching[k] = 1;
      a.force[i] += force;
      a.torque[i] -= Vec3(b.t1x[c], b.t1y[c], b.t1z[c]);
      const std::size_t j = b.partner[c];
      if (j < end) {
        a.force[j] -= force;
        a.torque[j] -= second_torque;
      }
    }
    b.count = 0;
  };
  for (std::size_t i = end; i-- > begin;) {
    const Vec3 x_i = a.x[i];
    const double R_i = a.radius[i], m_i = a.mass[i];
    // The row's sums start here and are completed by flush, in entry order.
    a.force[i] = m_i * g;
    a.torque[i] = Vec3::Zero();
    RowPairConstants row_pair(R_i, m_i);
    const ContactLists::Index row_end = a.offsets[i + 1];
    for (ContactLists::Index k = a.offsets[i]; k < row_end; ++k) {
      const auto j = a.partner[k];
      const Vec3 d = box.minimum_image(x_i - a.x[j]);
      const double R_j = a.radius[j];
      const double reach = R_i + R_j;
      const double r2 = d.squaredNorm();
      if (r2 >= reach * reach && !(Rows::can_bond && a.states[k].bond == BondState::intact)) {  // open, no bond
        const double reach_with_skin = reach + skin;
        release_entry(a.states[k], Rows::can_bond ? a.caches + k : nullptr, a.slots[k], a.touching[k],
                      r2 >= reach_with_skin * reach_with_skin);
        continue;
      }
      if (b.full()) flush();
      row_pair.set_partner(R_j, a.mass[j]);
      const std::size_t c = b.count++;
      b.entry[c] = k;
      b.row[c] = static_cast<std::uint32_t>(i);
      b.partner[c] = j;
      b.dx[c] = d.x();
      b.dy[c] = d.y();
      b.dz[c] = d.z();
      b.r2[c] = r2;
      b.reach[c] = reach;
      b.radius_1[c] = R_i;
      b.radius_2[c] = R_j;
      b.effective_radius[c] = row_pair.effective_radius;
      b.effective_mass[c] = row_pair.effective_mass;
      const Vec3 relative_velocity = a.v[i] - a.v[j];
      b.rvx[c] = relative_velocity.x();
      b.rvy[c] = relative_velocity.y();
      b.rvz[c] = relative_velocity.z();
      b.w1x[c] = a.w[i].x();
      b.w1y[c] = a.w[i].y();
      b.w1z[c] = a.w[i].z();
      b.w2x[c] = a.w[j].x();
      b.w2y[c] = a.w[j].y();
      b.w2z[c] = a.w[j].z();
      b.cap[c] = a.cap ? std::min(a.cap[i], a.cap[j]) : kNoCap;
      rows.gather(c, a.states[k]);
    }
  }
  flush();
}

// Called inside a parallel region for the thread's block [begin, end): every
// contact of its rows (pairs, then walls) into its own slot.
template <class Normal>
void Engine::contact_forces(const Normal& normal, double interval, std::size_t begin, std::size_t end) {
  Particles& P = particles_;
  const std::size_t n = P.size();
  const FastBox box(settings_.box);
  const double skin = settings_.skin;
  const double mu = settings_.particle_friction;
  const bool bonding = settings_.particle_bonding;
  const Vec3 g = settings_.gravity;
  // Raw arrays: a store into a history or a force slot could otherwise alias
  // every vector's bookkeeping and force a reload of it per contact.
  const Vec3* const x = P.position.data();
  const Vec3* const v = P.velocity.data();
  const Vec3* const w = P.angular_velocity.data();
  const double* const radius = P.radius.data();
  const double* const mass = P.mass.data();
  Vec3* const force_out = P.force.data();
  Vec3* const torque_out = P.torque.data();
  const ContactLists::Index* const offsets = &lists_.pair_begin_ref();
  const ContactLists::Index* const partner = lists_.partner_data();
  // The family decides at compile time whether the branch cache exists: for
  // Hertz the local ContactHistory below is only its ContactState (the
  // compiler drops the rest).
  constexpr bool cached = keeps_branch_cache<Normal>();
  ContactState* const states = lists_.pair_state_data();
  ContactBranchCache* const caches = cached ? lists_.pair_cache_data() : nullptr;
  ContactState* const wall_states = lists_.wall_state_data();
  ContactBranchCache* const wall_caches = cached ? lists_.wall_cache_data() : nullptr;
  PairForce* const slots = pair_forces_.data();
  std::uint8_t* const touching = pair_touching_.data();
  // Fracture caps (null until a granule fractures) and the bonds this thread
  // saw break (summed into bond_breaks_ at the end: integers, any order).
  const double* const cap = force_cap_.empty() ? nullptr : force_cap_.data();
  long breaks = 0;
  double* const slip_rows = slip_rows_.empty() ? nullptr : slip_rows_.data();  // [i]: row i, [n + i]: walls of i
  // A family that cannot bond never holds a bond open beyond contact.
  const auto held_open = [](const ContactState& state) {
    if constexpr (Normal::can_bond) return state.bond == BondState::intact;
    else return (static_cast<void>(state), false);
  };
  // The law works on a whole ContactHistory: joined from the lists' parts
  // before, split back after. Always inlined: called out of line (GCC's
  // choice, two call sites) the response and history went through memory
  // on every touching contact.
  const auto evaluate_contact = [&](const ContactPair& pair, const ContactKinematics& kin, ContactState& state,
                                    ContactBranchCache* cache) __attribute__((always_inline)) {
    ContactHistory history = join_history(state, cached ? cache : nullptr);
    const double spring2_old = slip_rows ? state.tangential_force.squaredNorm() : 0.0;
    const double k_old = state.tangential_stiffness;
    ContactResponse r = law_.evaluate_with(normal, pair, kin, history);
    // The law rewrites the branch cache only where h_max grows (new branches,
    // a remade bond) or a bond opens past its peak (its damage); otherwise it
    // holds what was read, so only the state goes back (88 B fewer stores per
    // touching contact on unloading, reloading and bonded branches).
    const bool cache_changed =
        cached && (history.h_max != state.h_max || history.bond_opening_max != cache->bond_opening_max);
    split_history(history, state, cache_changed ? cache : nullptr);
    if (slip_rows)  // what the tangential model took out: slip, less what the stiffness rescale put in
      r.slip_energy -= detail::SpringRescale<Normal::tangential_rule>::energy_gain(spring2_old, k_old,
                                                                                   r.tangential_stiffness);
    return r;
  };

  // The same rows in batches (batched_pair_rows), unless the slip energy is
  // tracked: Hertz–Mindlin whole in the kernel, the dissipative families
  // with their normal branch per contact.
  if (settings_.batch_contacts && !slip_rows) {
    const batch::StepConstants step{law_.damping_coefficient(), mu, interval, cap != nullptr};
    if constexpr (std::is_same_v<Normal, HertzNormal>) {
      HertzMindlinRows rows{batch::HertzMindlinConstants::of(normal, step), {}};
      batched_pair_rows(rows, begin, end);
    } else {
      static_assert(Normal::tangential_rule == TangentialRule::dissipative && Normal::can_bond);
      DissipativeRows<Normal> rows{normal, bonding, {step, 8.0 * normal.effective_shear_modulus()}, {}};
      batched_pair_rows(rows, begin, end);
      breaks += rows.breaks;
    }
  } else {
    for (std::size_t i = end; i-- > begin;) {  // rows in descending order (the order of the sums, engine.h)
      // v[i] and w[i] are read where a contact touches, not held for the row:
      // most rows have few touching entries, and held they were spilled.
      const Vec3 x_i = x[i];
      const double R_i = radius[i], m_i = mass[i];
      // Body 1's sums in row order (skipping a zero entry adds nothing).
      Vec3 F_i = m_i * g;
      Vec3 T_i = Vec3::Zero();
      double slip_i = 0;
      RowPairConstants row_pair(R_i, m_i);
      const ContactLists::Index row_end = offsets[i + 1];
      for (ContactLists::Index k = offsets[i]; k < row_end; ++k) {
        const auto j = partner[k];
        ContactState& state = states[k];
        const Vec3 d = box.minimum_image(x_i - x[j]);
        const double R_j = radius[j];
        const double reach = R_i + R_j;
        const double r2 = d.squaredNorm();
        if (r2 >= reach * reach && !held_open(state)) {
          const double reach_with_skin = reach + skin;
          release_entry(state, cached ? caches + k : nullptr, slots[k], touching[k],
                        r2 >= reach_with_skin * reach_with_skin);  // gap >= skin, without a square root
          continue;
        }
        const double distance = std::sqrt(r2);
        const double h = reach - distance;
        // d / distance, not d * (1 / distance): one division instead of three,
        // but not the same bits, and the last step's punch force of the
        // benchmark (a chaotic packing) moved from -2.06 % to -5.15 % of
        // LIGGGHTS's at 20 000 steps (limit 5 %).
        const Vec3 n_ij = d / distance;
        row_pair.set_partner(R_j, mass[j]);
        // ContactPair::particles, spelt out so that it inlines.
        // A fractured granule bonds no more (cap pointer only set once one has).
        const ContactPair pair{row_pair.effective_radius, row_pair.effective_mass, mu,
                               bonding && (!cap || (cap[i] == kNoCap && cap[j] == kNoCap))};
        const ContactKinematics kin =
            contact_kinematics(h, n_ij, v[i] - v[j], R_i - 0.5 * h, w[i], R_j - 0.5 * h, w[j], interval);
        ContactResponse r = evaluate_contact(pair, kin, state, cached ? caches + k : nullptr);
        if constexpr (Normal::can_bond) breaks += r.bond_broke;
        if (cap) cap_force(r, std::min(cap[i], cap[j]));
        slip_i += r.slip_energy;
        PairForce& out = slots[k];
        touching[k] = 1;
        const Vec3 force = r.normal_force * n_ij + r.tangential_force;
        const Vec3 normal_cross_force = n_ij.cross(r.tangential_force);
        const double half_approach = 0.5 * h;
        out.force = force;
        out.second_torque = (R_j - half_approach) * normal_cross_force;
        F_i += force;
        T_i -= (R_i - half_approach) * normal_cross_force;
        if (j < end) {  // body 2 in this block: its row is summed, its other contacts follow
          force_out[j] -= force;
          torque_out[j] -= out.second_torque;
        }
      }
      force_out[i] = F_i;
      torque_out[i] = T_i;
      if (slip_rows) slip_rows[i] = slip_i;
    }
  }

  for (std::size_t i = begin; i < end; ++i) {
    for (auto q = lists_.wall_begin(i); q < lists_.wall_end(i); ++q) {
      const Wall& wall = walls_[lists_.wall_of(q)];
      ContactState& state = wall_states[q];
      ContactBranchCache* const cache = cached ? wall_caches + q : nullptr;
      WallForce& out = wall_forces_[q];
      const Wall::Proximity near = wall.proximity(P.position[i]);
      const double R_i = P.radius[i];
      const double h = R_i - near.distance;
      if (h <= 0 && !held_open(state)) {
        release(state, cache, -h >= skin);
        out = WallForce{};
        continue;
      }
      const ContactPair pair{R_i, P.mass[i], wall.friction,
                             wall.bonding && (!cap || cap[i] == kNoCap)};  // ContactPair::wall
      const ContactKinematics kin = contact_kinematics(h, near.normal, P.velocity[i] - wall.velocity, near.distance,
                                                       P.angular_velocity[i], 0.0, Vec3::Zero(), interval);
      ContactResponse r = evaluate_contact(pair, kin, state, cache);
      if constexpr (Normal::can_bond) breaks += r.bond_broke;
      if (cap) cap_force(r, cap[i]);
      if (slip_rows) slip_rows[n + i] += r.slip_energy;
      out.force = r.normal_force * near.normal + r.tangential_force;
      out.torque = -near.distance * near.normal.cross(r.tangential_force);
    }
  }
  if constexpr (Normal::can_bond) {
    if (breaks != 0) {
#pragma omp atomic
      bond_breaks_ += breaks;
    }
  }
}

// Called inside a parallel region, after the barrier that follows
// contact_forces, for the thread's block: each particle adds to its own row's
// sum (left in P.force/P.torque) the contacts where it is body 2 and its
// walls, in list order (deterministic, no atomics), then (kick > 0) takes its
// closing half kick, then `then(i)` (the next step's kick and drift).
template <class Then>
void Engine::sum_forces(double kick, std::size_t begin, std::size_t end, const Then& then) {
  Particles& P = particles_;
  Vec3* const force = P.force.data();
  Vec3* const torque = P.torque.data();
  Vec3* const v = P.velocity.data();
  Vec3* const w = P.angular_velocity.data();
  const double* const inv_m = P.inverse_mass.data();
  const double* const inv_I = P.inverse_inertia.data();
  const ContactLists::Index* const second_offsets = &lists_.second_begin_ref();
  const ContactLists::Index* const second = lists_.second_data();
  const ContactLists::Index* const wall_offsets = &lists_.wall_begin_ref();
  const PairForce* const slots = pair_forces_.data();
  const WallForce* const wall_slots = wall_forces_.data();
  // Entries below this one belong to rows of earlier blocks (rows are stored
  // in order): contacts whose body 1 another thread evaluated.
  const ContactLists::Index first_entry = (&lists_.pair_begin_ref())[begin];
  for (std::size_t i = begin; i < end; ++i) {
    Vec3 F = force[i];
    Vec3 T = torque[i];
    // i's contacts as body 2 with a body 1 of an earlier block: the first
    // entries of its transposed row (ascending body 1), taken in descending
    // order after those of its own block (contact_forces).
    const ContactLists::Index second_begin = second_offsets[i], second_end = second_offsets[i + 1];
    ContactLists::Index cross_end = second_begin;
    while (cross_end < second_end && second[cross_end] < first_entry) ++cross_end;
    for (ContactLists::Index s = cross_end; s-- > second_begin;) {
      // Zero unless touching: read whatever it holds rather than branch on
      // pair_touching_ (skipping the open ones on that byte: 4-6 % more CPU
      // time on the benchmark, a mispredicted branch per open entry).
      const PairForce& c = slots[second[s]];
      F -= c.force;
      T -= c.second_torque;
    }
    const ContactLists::Index wall_end = wall_offsets[i + 1];
    for (ContactLists::Index q = wall_offsets[i]; q < wall_end; ++q) {
      F += wall_slots[q].force;
      T += wall_slots[q].torque;
    }
    force[i] = F;
    torque[i] = T;
    if (kick > 0) {
      v[i] += (kick * inv_m[i]) * F;
      w[i] += (kick * inv_I[i]) * T;
    }
    then(i);
  }
}

Vec3 Engine::pair_force(std::size_t i, std::size_t j) const {
  const long k = lists_.find_pair(i, j);
  if (k < 0 || static_cast<std::size_t>(k) >= pair_forces_.size() || !pair_touching_[k]) return Vec3::Zero();
  return i < j ? pair_forces_[k].force : Vec3(-pair_forces_[k].force);
}

Vec3 Engine::wall_contact_force(std::size_t i, std::size_t wall) const {
  const long q = lists_.find_wall(i, wall);
  if (q < 0 || static_cast<std::size_t>(q) >= wall_forces_.size()) return Vec3::Zero();
  return wall_forces_[q].force;
}

const ContactHistory* Engine::pair_history(std::size_t i, std::size_t j) const {
  const long k = lists_.find_pair(i, j);
  if (k < 0) return nullptr;
  history_copy_ = lists_.pair_history(static_cast<ContactLists::Index>(k));
  return &history_copy_;
}

const ContactHistory* Engine::wall_history(std::size_t i, std::size_t wall) const {
  const long q = lists_.find_wall(i, wall);
  if (q < 0) return nullptr;
  history_copy_ = lists_.wall_history(static_cast<ContactLists::Index>(q));
  return &history_copy_;
}

long Engine::touching_pairs() const {
  long count = 0;
  const Particles& P = particles_;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (auto k = lists_.pair_begin(i); k < lists_.pair_end(i); ++k) {
      const auto j = lists_.partner(k);
      const double reach = P.radius[i] + P.radius[j];
      if (settings_.box.minimum_image(P.position[i] - P.position[j]).squaredNorm() < reach * reach) ++count;
    }
  return count;
}

double Engine::tangential_spring_energy() const {
  double e = 0;
  const auto add = [&](const ContactState& h) {
    if (h.tangential_stiffness > 0) e += 0.5 * h.tangential_force.squaredNorm() / h.tangential_stiffness;
  };
  for (std::size_t k = 0; k < lists_.pair_entries(); ++k) add(lists_.pair_state(static_cast<ContactLists::Index>(k)));
  for (std::size_t q = 0; q < lists_.wall_entries(); ++q) add(lists_.wall_state(static_cast<ContactLists::Index>(q)));
  return e;
}

std::size_t Engine::memory_bytes() const {
  const Particles& P = particles_;
  return bytes(P.position) + bytes(P.velocity) + bytes(P.angular_velocity) + bytes(P.force) + bytes(P.torque) +
         bytes(P.radius) + bytes(P.mass) + bytes(P.inverse_mass) + bytes(P.inverse_inertia) + lists_.memory_bytes() +
         bytes(pair_forces_) + bytes(pair_touching_) + bytes(wall_forces_);
}

long Engine::intact_bonds() const {
  long count = 0;
  for (std::size_t e = 0; e < lists_.pair_entries(); ++e)
    count += lists_.pair_state(static_cast<ContactLists::Index>(e)).bond == BondState::intact;
  return count;
}

void Engine::love_weber_stress(std::vector<Eigen::Matrix3d>& stress) const {
  const Particles& P = particles_;
  const std::size_t n = P.size();
  stress.assign(n, Eigen::Matrix3d::Zero());
  // f (x) x_c, x_c the branch vector from the centre to the contact point
  // (symmetrised at the end), the point where the force loop applies the
  // contact force (its torque arms, PairForce): a pair at approach h is
  // flattened by h/2 each (DESIGN.md; the law's equivalent equal pair), so
  // |x_c| = R - h/2 and the two branch vectors of one contact meet (l_i + l_j =
  // |x_i - x_j|: the granule stresses sum to the packing's (1/V) sum f (x)
  // (x_i - x_j); Christoffersen, Mehrabadi & Nemat-Nasser 1981). A rigid wall
  // takes none of it: |x_c| = R - h, the centre's distance to the wall. A
  // granule between plates closed by h_p then has sigma_zz = -F (2R - h_p) / V,
  // the FE plate granule's -F H / V (fem/granule_stress.h).
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = lists_.pair_begin(i); k < lists_.pair_end(i); ++k) {
      if (k >= pair_touching_.size() || !pair_touching_[k]) continue;
      const std::size_t j = lists_.partner(k);
      const Vec3 d = settings_.box.minimum_image(P.position[i] - P.position[j]);
      const double distance = d.norm();
      const double half_approach = 0.5 * (P.radius[i] + P.radius[j] - distance);
      const Vec3& f = pair_forces_[k].force;  // on i, at -l_i n; -f on j, at +l_j n
      const Eigen::Matrix3d dyad = f * (d / distance).transpose();
      stress[i] -= (P.radius[i] - half_approach) * dyad;
      stress[j] -= (P.radius[j] - half_approach) * dyad;
    }
    for (auto q = lists_.wall_begin(i); q < lists_.wall_end(i); ++q) {
      if (q >= wall_forces_.size()) continue;
      const Vec3& f = wall_forces_[q].force;
      if (f.squaredNorm() == 0) continue;
      const Wall::Proximity near = walls_[lists_.wall_of(q)].proximity(P.position[i]);
      stress[i] -= near.distance * f * near.normal.transpose();
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double volume = 4.0 / 3.0 * M_PI * std::pow(P.radius[i], 3);
    const Eigen::Matrix3d sym = 0.5 * (stress[i] + stress[i].transpose());
    stress[i] = sym / volume;
  }
}

void Engine::fracture_particle(std::size_t i, double force_cap) {
  if (force_cap_.empty()) force_cap_.assign(particles_.size(), kNoCap);
  if (force_cap_[i] == kNoCap) ++fractured_count_;
  force_cap_[i] = std::min(force_cap_[i], force_cap);
  // Every bond of the granule breaks: the crack runs through its bonded necks.
  const auto break_bond = [&](ContactState& h) {
    if (h.bond == BondState::intact) {
      h.bond = BondState::broken;
      ++bond_breaks_;
    }
  };
  for (auto k = lists_.pair_begin(i); k < lists_.pair_end(i); ++k) break_bond(lists_.pair_state(k));
  for (auto s = lists_.second_begin(i); s < lists_.second_end(i); ++s)
    break_bond(lists_.pair_state(lists_.second_entry(s)));
  for (auto q = lists_.wall_begin(i); q < lists_.wall_end(i); ++q) break_bond(lists_.wall_state(q));
}

namespace {
constexpr std::uint64_t state_magic = 0x6762646d73746174ULL;  // "gbdmstat"
constexpr std::uint32_t state_version = 2;  // 2: + bond break count

void put_particles(binary::Writer& out, const Particles& P) {
  out.put(P.position);
  out.put(P.velocity);
  out.put(P.angular_velocity);
  out.put(P.force);
  out.put(P.torque);
  out.put(P.radius);
  out.put(P.mass);
  out.put(P.inverse_mass);
  out.put(P.inverse_inertia);
}
void get_particles(binary::Reader& in, Particles& P) {
  in.get(P.position);
  in.get(P.velocity);
  in.get(P.angular_velocity);
  in.get(P.force);
  in.get(P.torque);
  in.get(P.radius);
  in.get(P.mass);
  in.get(P.inverse_mass);
  in.get(P.inverse_inertia);
  const std::size_t n = P.position.size();
  for (const std::size_t m : {P.velocity.size(), P.angular_velocity.size(), P.force.size(), P.torque.size(),
                              P.radius.size(), P.mass.size(), P.inverse_mass.size(), P.inverse_inertia.size()})
    if (m != n) in.fail("has particle arrays of different lengths");
}
void put_wall(binary::Writer& out, const Wall& w) {
  out.put(w.name);
  out.put(w.shape);
  out.put(w.point);
  out.put(w.normal);
  out.put(w.radius);
  out.put(w.velocity);
  out.put(w.control);
  out.put(w.target_force);
  out.put(w.servo_gain);
  out.put(w.servo_max_speed);
  out.put(w.friction);
  out.put(static_cast<std::uint8_t>(w.bonding));
  out.put(w.displacement);
  out.put(w.force);
}
void get_wall(binary::Reader& in, Wall& w) {
  in.get(w.name);
  in.get(w.shape);
  in.get(w.point);
  in.get(w.normal);
  in.get(w.radius);
  in.get(w.velocity);
  in.get(w.control);
  in.get(w.target_force);
  in.get(w.servo_gain);
  in.get(w.servo_max_speed);
  in.get(w.friction);
  w.bonding = in.get<std::uint8_t>() != 0;
  in.get(w.displacement);
  in.get(w.force);
}
}  // namespace

void Engine::save_state(std::ostream& out_stream) const {
  binary::Writer out(out_stream);
  out.put(state_magic);
  out.put(state_version);
  out.put(time_);
  out.put(steps_);
  out.put(rebuilds_);
  out.put(static_cast<std::uint8_t>(ready_));
  put_particles(out, particles_);
  out.put(static_cast<std::uint64_t>(walls_.size()));
  for (const Wall& w : walls_) put_wall(out, w);
  lists_.save(out);
  out.put(original_index_);
  out.put(force_cap_);
  out.put(fractured_count_);
  out.put(bond_breaks_);
}

void Engine::restore_state(std::istream& in_stream, const std::string& name) {
  binary::Reader in(in_stream, name);
  if (in.get<std::uint64_t>() != state_magic) in.fail("is not a greenbody-dem engine state");
  if (in.get<std::uint32_t>() != state_version) in.fail("has another format version");
  in.get(time_);
  in.get(steps_);
  in.get(rebuilds_);
  const bool was_ready = in.get<std::uint8_t>() != 0;
  get_particles(in, particles_);
  const auto walls = in.get<std::uint64_t>();
  if (walls > 1024) in.fail("holds an implausible number of walls");
  walls_.assign(walls, Wall{});
  for (Wall& w : walls_) get_wall(in, w);
  lists_.load(in);
  if (lists_.position_at_build_data() != nullptr && !lists_.built_for(particles_.size(), walls_.size()))
    in.fail("has contact lists of another system");
  for (std::size_t q = 0; q < lists_.wall_entries(); ++q)
    if (lists_.wall_of(static_cast<ContactLists::Index>(q)) >= walls_.size()) in.fail("has a contact with no wall");
  in.get(original_index_);
  in.get(force_cap_);
  in.get(fractured_count_);
  in.get(bond_breaks_);
  if (!force_cap_.empty() && force_cap_.size() != particles_.size()) in.fail("has fracture state of another system");
  // The slots the force loop writes: zero is what an untouched slot holds,
  // and every touching slot is rewritten before it is summed.
  pair_forces_.assign(lists_.pair_entries(), PairForce{});
  pair_touching_.assign(lists_.pair_entries(), 0);
  wall_forces_.assign(lists_.wall_entries(), WallForce{});
  limits_ = dem::time_step_limits(law_, particles_, settings_.stiffness_approach_over_radius);
  check_time_step(settings_.time_step, limits_, settings_.rayleigh_fraction_limit);
  ready_ = was_ready;
}

void Engine::set_time_step(double dt) {
  limits_ = dem::time_step_limits(law_, particles_, settings_.stiffness_approach_over_radius);
  check_time_step(dt, limits_, settings_.rayleigh_fraction_limit);
  settings_.time_step = dt;
}

long Engine::drop_particles(const std::vector<char>& keep) {
  Particles& P = particles_;
  const std::size_t n = P.size();
  std::vector<long> new_index(n, -1);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) new_index[i] = static_cast<long>(kept++);
  if (kept == n) return 0;
  const auto compress = [&](auto& v) {
    if (v.empty()) return;
    for (std::size_t i = 0; i < n; ++i)
      if (new_index[i] >= 0) v[static_cast<std::size_t>(new_index[i])] = v[i];
    v.resize(kept);
  };
  compress(P.position);
  compress(P.velocity);
  compress(P.angular_velocity);
  compress(P.force);
  compress(P.torque);
  compress(P.radius);
  compress(P.mass);
  compress(P.inverse_mass);
  compress(P.inverse_inertia);
  compress(original_index_);
  compress(force_cap_);
  fractured_count_ = 0;
  for (const double c : force_cap_) fractured_count_ += c < kNoCap;
  lists_.drop_particles(new_index, kept);
  rebuild_lists();
  compute_forces(0.0);
  return static_cast<long>(n - kept);
}

void Engine::replace_walls(std::vector<Wall> walls) {
  walls_ = std::move(walls);
  lists_.forget_walls();
  rebuild_lists();
  compute_forces(0.0);
}

}  // namespace greenbody::dem
