// The adaptive team size (dem/engine/team_policy.h): the policy's decisions
// from made-up timings (no clock in these tests), and an engine whose team
// changes size gives bitwise the fixed teams' results.
#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <limits>
#include <vector>

#include "dem/engine/team_policy.h"
#include "test_engine_fixtures.h"

namespace greenbody::dem {
namespace {
using namespace testing;

// A simulated machine: segments of `work` particle-steps that take
// seconds_per_work[t] per particle-step on t threads (t = 1, 2).
struct Machine {
  std::array<double, 3> seconds_per_work{0, 1.1e-7, 0.65e-7};  // idle cores: 2 threads 1.69x one
  double work = 1e5;                                           // 11 ms at one thread
};
// One core busy with another process: 2 threads 3.6x slower than one.
Machine shared_core() {
  Machine m;
  m.seconds_per_work = {0, 1.1e-7, 4e-7};
  return m;
}

// Runs segments on the policy's teams for `seconds` of simulated wall time;
// returns the team of each segment.
std::vector<int> run_for(TeamPolicy& policy, int requested, const Machine& m, double seconds) {
  std::vector<int> teams;
  for (double t = 0; t < seconds;) {
    const int team = policy.team(requested);
    const double s = m.work * m.seconds_per_work[team];
    policy.record(requested, team, m.work, s);
    teams.push_back(team);
    t += s;
  }
  return teams;
}
long count(const std::vector<int>& teams, int team) {
  long k = 0;
  for (const int t : teams) k += t == team;
  return k;
}

TEST(TeamPolicy, OneThreadRequestedIsNeverProbed) {
  TeamPolicy policy;
  const std::vector<int> teams = run_for(policy, 1, Machine{}, 5.0);
  EXPECT_EQ(count(teams, 1), static_cast<long>(teams.size()));
  EXPECT_EQ(policy.probes(), 0);
}

// Idle cores: the requested team stays; one probe of a single thread after the
// first reference (>= 20 ms at 2 threads: 4 segments of 6.5 ms), then probes
// 0.5, 1, 2, 4, 4 s apart, each of 2 one-thread segments (22 ms).
TEST(TeamPolicy, KeepsTheRequestedTeamWhenItIsFaster) {
  TeamPolicy policy;
  const Machine idle;
  const std::vector<int> teams = run_for(policy, 2, idle, 0.05);
  ASSERT_GE(teams.size(), 7u);
  EXPECT_EQ(std::vector<int>(teams.begin(), teams.begin() + 7), (std::vector<int>{2, 2, 2, 2, 1, 1, 2}));
  EXPECT_EQ(policy.team(2), 2);
  TeamPolicy longer;
  const std::vector<int> run = run_for(longer, 2, idle, 12.0);
  EXPECT_EQ(longer.switches(), 0);
  // Probes at ~0.02 s, then after 0.5, 1, 2, 4 and 4 s on 2 threads (11.5 s).
  EXPECT_EQ(longer.probes(), 6);
  EXPECT_EQ(count(run, 1), 2 * 6);
  // What the probes cost: < 1 % of the run's time.
  EXPECT_LT(static_cast<double>(count(run, 1)) * idle.work * (idle.seconds_per_work[1] - idle.seconds_per_work[2]), 0.01 * 12.0);
}

// One core busy with another process: 2 threads 4x slower than one. The first
// probe switches to one thread; the probes of 2 threads every 0.5 s .. 4 s
// then confirm it.
TEST(TeamPolicy, RunsOnOneThreadWhenACoreIsShared) {
  const Machine shared = shared_core();
  TeamPolicy policy;
  const std::vector<int> teams = run_for(policy, 2, shared, 10.0);
  EXPECT_EQ(policy.switches(), 1);
  EXPECT_EQ(policy.team(2), 1);
  // 20 ms of 2-thread reference (1 segment of 40 ms), then one thread.
  EXPECT_EQ(teams[0], 2);
  EXPECT_EQ(teams[1], 1);
  // Time on the slow team: the reference and one 40 ms segment per probe
  // (0.5, 1, 2, 4 s apart after the switch: 4 probes in 10 s).
  EXPECT_EQ(policy.probes(), 5);
  EXPECT_EQ(count(teams, 2), 5);
}

// The load ends: the next probe of the requested team finds it faster and
// switches back.
TEST(TeamPolicy, ReturnsToTheRequestedTeamWhenTheLoadEnds) {
  const Machine shared = shared_core();
  TeamPolicy policy;
  run_for(policy, 2, shared, 1.0);
  ASSERT_EQ(policy.team(2), 1);
  const std::vector<int> teams = run_for(policy, 2, Machine{}, 3.0);
  EXPECT_EQ(policy.switches(), 2);
  EXPECT_EQ(policy.team(2), 2);
  EXPECT_GT(count(teams, 2), count(teams, 1));
}

// Hysteresis: the other size must be faster by more than switch_margin (10 %).
TEST(TeamPolicy, SwitchesOnlyBeyondTheMargin) {
  for (const auto& [one_over_two, switched] : {std::pair{0.95, false}, std::pair{0.91, false},
                                               std::pair{0.89, true}, std::pair{0.5, true}}) {
    Machine m;
    m.seconds_per_work = {0, one_over_two * 1e-7, 1e-7};
    TeamPolicy policy;
    run_for(policy, 2, m, 0.1);  // the reference and the first probe
    EXPECT_EQ(policy.probes(), 1) << one_over_two;
    EXPECT_EQ(policy.switches(), switched ? 1 : 0) << one_over_two;
  }
}

// The reference is the chosen team's latest measure_s seconds, not the run's
// mean: 0.3 s of cheap steps on 2 threads (a loose packing, idle cores), then
// dearer steps with a core shared: the second probe (1 thread, 1.7e-7 s per
// particle-step) is slower than the run's mean on 2 threads (~0.5e-7) but
// faster than the latest 2-thread segments (4e-7): it switches.
TEST(TeamPolicy, ComparesWithTheLatestSegments) {
  TeamPolicy policy;
  Machine early;
  early.seconds_per_work = {0, 1.1e-7, 0.3e-7};
  run_for(policy, 2, early, 0.3);
  ASSERT_EQ(policy.probes(), 1);
  ASSERT_EQ(policy.switches(), 0);
  Machine dense;
  dense.seconds_per_work = {0, 1.7e-7, 4e-7};
  run_for(policy, 2, dense, 0.6);
  EXPECT_EQ(policy.probes(), 2);
  EXPECT_EQ(policy.switches(), 1);
  EXPECT_EQ(policy.team(2), 1);
}

// While a size is measured the engine runs short segments: one step before
// any rate is known, then about measure_s / 4 at the rate seen; none once the
// reference spans measure_s; the probe starts again from one step.
TEST(TeamPolicy, ShortSegmentsWhileMeasuring) {
  TeamPolicy policy;
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(policy.piece_work(1), inf);  // one thread: nothing to measure
  EXPECT_EQ(policy.piece_work(2), 0);    // no rate yet: one step
  policy.record(2, 2, 5000, 0.004);      // one step of N = 5000 in 4 ms
  EXPECT_DOUBLE_EQ(policy.piece_work(2), 0.25 * 0.02 * 5000 / 0.004);
  policy.record(2, 2, 6250, 0.005);
  policy.record(2, 2, 6250, 0.005);
  policy.record(2, 2, 6250, 0.005);
  policy.record(2, 2, 6250, 0.005);  // 24 ms: the reference is complete, a probe starts
  ASSERT_EQ(policy.probes(), 1);
  EXPECT_EQ(policy.team(2), 1);
  EXPECT_EQ(policy.piece_work(2), 0);
  policy.record(2, 1, 5000, 0.001);
  EXPECT_DOUBLE_EQ(policy.piece_work(2), 0.25 * 0.02 * 5000 / 0.001);
  policy.record(2, 1, 100000, 0.02);  // the probe is done: 1 thread 4.2x faster
  EXPECT_EQ(policy.switches(), 1);
  // The probe became the new reference: up to the next probe, 0.5 s later.
  EXPECT_DOUBLE_EQ(policy.piece_work(2), 0.5 * 100000 / 0.02);
}

// A new request (omp_set_num_threads between runs) starts afresh.
TEST(TeamPolicy, ANewRequestStartsAfresh) {
  const Machine shared = shared_core();
  TeamPolicy policy;
  run_for(policy, 2, shared, 0.5);
  ASSERT_EQ(policy.team(2), 1);
  EXPECT_EQ(policy.team(3), 3);
  policy.record(3, 3, 1e5, 0.01);
  EXPECT_EQ(policy.team(3), 3);
}

// The engine changes its team between segments without changing a bit: an
// adaptive engine made to switch at every probe (probe after every segment,
// any probe "faster") equals fixed teams of 1 and 2, bonds and walls included.
TEST(EngineTeam, AnAdaptiveTeamGivesTheFixedTeamsBits) {
  const int saved = omp_get_max_threads();
  const auto run = [&](int threads, bool adaptive) {
    omp_set_num_threads(threads);
    EngineSettings s = falling_gas_settings();
    s.parallel_threshold = 0;  // use the team even for this small system
    s.adaptive_team = adaptive;
    s.team_policy.measure_s = 0;
    s.team_policy.probe_after_s = 0;
    s.team_policy.longest_probe_after_s = 0;
    s.team_policy.switch_margin = -1e6;
    Engine engine = falling_gas(elastic_plastic_law(), s);
    engine.run(1000);
    engine.run(2000);
    return engine;
  };
  const Engine one = run(1, false), two = run(2, false), adaptive = run(2, true);
  omp_set_num_threads(saved);
  const auto same = [](const Engine& a, const Engine& b) {
    const Particles &p = a.particles(), &q = b.particles();
    return p.position == q.position && p.velocity == q.velocity && p.angular_velocity == q.angular_velocity &&
           p.force == q.force && p.torque == q.torque && a.walls()[0].force == b.walls()[0].force;
  };
  EXPECT_TRUE(same(one, adaptive));
  EXPECT_TRUE(same(two, adaptive));
  EXPECT_GT(one.touching_pairs(), 0);
  EXPECT_GT(one.walls()[0].force.norm(), 0);
  // It did change: steps on both sizes, a switch at every probe.
  const std::vector<long>& on_team = adaptive.steps_on_team();
  ASSERT_EQ(on_team.size(), 3u);
  EXPECT_GT(on_team[1], 0);
  EXPECT_GT(on_team[2], 0);
  EXPECT_EQ(on_team[1] + on_team[2], 3000);
  EXPECT_GE(adaptive.team_policy().switches(), 4);
  // Fixed teams count their steps too, and never probe.
  EXPECT_EQ(two.steps_on_team(), (std::vector<long>{0, 0, 3000}));
  EXPECT_EQ(two.team_policy().probes(), 0);
}

}  // namespace
}  // namespace greenbody::dem
