// The engine's team barrier (dem/engine/team_barrier.h).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "dem/engine/team_barrier.h"

namespace greenbody::dem {
namespace {

// Each thread writes its slot for round r, waits, then checks every slot holds
// r (the writes of all threads before the barrier are visible after it), and
// waits again before the next round's write. A barrier that lets a thread
// through before the last arrival, or without the release/acquire ordering,
// shows as a slot of another round.
long stale_reads(int threads, std::chrono::nanoseconds spin, int rounds) {
  TeamBarrier barrier(spin);
  std::vector<long> slot(static_cast<std::size_t>(threads) * 16, -1);  // 16 apart: no false sharing
  std::vector<long> stale(static_cast<std::size_t>(threads), 0);
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t)
    team.emplace_back([&, t] {
      for (int r = 0; r < rounds; ++r) {
        slot[16 * static_cast<std::size_t>(t)] = r;
        barrier.wait(threads);
        for (int u = 0; u < threads; ++u) stale[static_cast<std::size_t>(t)] += slot[16 * static_cast<std::size_t>(u)] != r;
        barrier.wait(threads);
      }
    });
  for (auto& thread : team) thread.join();
  long total = 0;
  for (const long s : stale) total += s;
  return total;
}

TEST(TeamBarrier, EveryThreadSeesTheOthersWritesAfterEachWait) {
  // Spinning (the default bound) and sleeping at once (spin 0: every wait
  // goes through the futex), 2 and 3 threads (more threads than the CI's cores).
  EXPECT_EQ(stale_reads(2, TeamBarrier::default_spin, 5000), 0);
  EXPECT_EQ(stale_reads(3, TeamBarrier::default_spin, 1000), 0);
  EXPECT_EQ(stale_reads(2, std::chrono::nanoseconds(0), 1000), 0);
  EXPECT_EQ(stale_reads(3, std::chrono::nanoseconds(0), 1000), 0);
}

TEST(TeamBarrier, ATeamOfOneNeverWaits) {
  TeamBarrier barrier(std::chrono::seconds(10));  // a wait would spin 10 s, then sleep for ever
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 1000; ++k) barrier.wait(1);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

}  // namespace
}  // namespace greenbody::dem
