#pragma once
// A barrier for the engine's OpenMP team whose waiting policy is the
// engine's, not the environment's (libgomp reads OMP_WAIT_POLICY and
// GOMP_SPINCOUNT once, when it is loaded, so a tool cannot choose them):
//
//   - a waiting thread spins on the barrier's generation word with the CPU's
//     pause hint for at most `spin` (default 100 us): the other thread of a
//     step arrives within tens of microseconds on idle cores, and a futex
//     sleep/wake-up costs about that much again (bench/dem_compact/README.md,
//     session 7);
//   - then it sleeps in the kernel (Linux futex) until the last thread
//     arrives, so a thread whose partner was descheduled (a shared or
//     oversubscribed machine) gives its core away instead of burning it
//     (libgomp's default spins ~300 000 pause instructions, about 13 ms here,
//     which made 2 threads 19x slower than one under load).
//
// Sense reversal by a generation counter (Mellor-Crummey & Scott, ACM TOCS 9
// (1991) 21-65, the centralised barrier): the last of the `threads` arrivals
// resets the count and advances the generation; the others wait for the
// generation to change. The arrival is an acq_rel read-modify-write and the
// release a release store, so everything a thread wrote before wait() is
// visible to every thread after it (as at an `omp barrier`). The team size is
// passed to every wait() (omp_get_num_threads() of the current region), so
// one barrier serves any team. Copies start fresh: the state only means
// something inside a region.
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdint>

#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#else
#include <thread>
#endif

namespace greenbody::dem {

class TeamBarrier {
 public:
  static constexpr std::chrono::nanoseconds default_spin{100000};

  explicit TeamBarrier(std::chrono::nanoseconds spin = default_spin) : spin_(spin) {}
  TeamBarrier(const TeamBarrier& other) : spin_(other.spin_) {}
  TeamBarrier& operator=(const TeamBarrier& other) {
    spin_ = other.spin_;
    return *this;
  }

  std::chrono::nanoseconds spin() const { return spin_; }
  void set_spin(std::chrono::nanoseconds spin) { spin_ = spin; }

  // Called by each of the `threads` threads of the team; returns once all have called it.
  void wait(int threads) {
    if (threads <= 1) return;
    const std::uint32_t generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == threads - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      // seq_cst store then seq_cst load, against the sleeper's seq_cst
      // increment then load: one of the two sees the other (no lost wake-up).
      generation_.store(generation + 1, std::memory_order_seq_cst);
      if (sleepers_.load(std::memory_order_seq_cst) > 0) wake_all();
      return;
    }
    using clock = std::chrono::steady_clock;
    const auto deadline = clock::now() + spin_;
    // The clock costs about two pause instructions: read it every 16.
    for (;;) {
      for (int k = 0; k < 16; ++k) {
        if (generation_.load(std::memory_order_acquire) != generation) return;
        pause();
      }
      if (clock::now() >= deadline) break;
    }
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    while (generation_.load(std::memory_order_seq_cst) == generation) sleep_while(generation);
    sleepers_.fetch_sub(1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
  }

 private:
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield");
#endif
  }
#if defined(__linux__)
  // FUTEX_WAIT returns at once if the word no longer holds `generation`
  // (checked in the kernel, atomically with going to sleep).
  void sleep_while(std::uint32_t generation) {
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&generation_), FUTEX_WAIT_PRIVATE, generation, nullptr,
            nullptr, 0);
  }
  void wake_all() {
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&generation_), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr,
            0);
  }
#else
  void sleep_while(std::uint32_t) { std::this_thread::yield(); }
  void wake_all() {}
#endif
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                    std::atomic<std::uint32_t>::is_always_lock_free,
                "the futex word must be a plain 32-bit integer");

  std::chrono::nanoseconds spin_;
  // Apart from each other: arrivals write one line, waiters read the other.
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};
  std::atomic<int> sleepers_{0};
};

}  // namespace greenbody::dem
