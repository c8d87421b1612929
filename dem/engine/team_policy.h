#pragma once
// The adaptive team size of the engine ("auto" threads): run on the team the
// user asked for or on one thread, whichever has been faster lately.
//
// Why: on a shared machine a team of 2 whose second core is busy with another
// process waits at every barrier for a thread the scheduler has parked (a run
// on 2 threads was 4x slower than on 1 with one core busy, bench/dem_compact
// ratios.sh PARTS=shared). The engine's results do not depend on its team size
// (engine.h, "Determinism"), so it may change the size between two segments
// of steps without changing a bit.
//
// How: the engine hands over each segment it ran (steps on one team, list
// rebuilds included; piece_work() says how long) as particle-steps and wall
// seconds. The policy keeps the last `measure_s` seconds of
// segments on the chosen team as its reference; after `probe_after_s` seconds
// on the chosen team it runs the other size (one thread, or the requested
// team) for at least `measure_s`, and switches to it only if it was faster by
// more than `switch_margin` (hysteresis: noise of a loaded machine does not
// flip it). A probe that confirms the choice doubles the time to the next
// probe (up to `longest_probe_after_s`: a long run on idle cores pays little
// for its probes); a switch starts again from `probe_after_s` (the load that
// made it may end). The first probe comes after the first reference.
//
// While a size is being measured (at the start, and during a probe) the
// engine runs short segments of piece_work() particle-steps (about a quarter
// of measure_s at the rate seen so far; one step before any rate): a probe of
// a team that has become very slow (one step took 15 ms with a core shared
// and libgomp spinning) costs about measure_s. Otherwise a segment lasts
// until the next probe is due (at least measure_s).
//
// The policy reads no clock: its time is the sum of the seconds it is given
// (so its decisions can be tested with made-up timings).
#include <deque>

namespace greenbody::dem {

struct TeamPolicySettings {
  double measure_s = 0.02;             // shortest measurement of either team size [s]
  double probe_after_s = 0.5;          // on the chosen team before the next probe [s]
  double longest_probe_after_s = 4.0;  // the most that grows to while probes confirm [s]
  double switch_margin = 0.1;          // switch when the other size takes < (1 - this) x the time per step
};

class TeamPolicy {
 public:
  explicit TeamPolicy(TeamPolicySettings settings = {}) : settings_(settings) {}

  // The team for the next segment when `requested` threads are asked for
  // (1 or `requested`).
  int team(int requested) const;
  // The segment just run on `team` threads (what team(requested) returned):
  // `particle_steps` in `seconds` of wall time. A new `requested` starts afresh.
  void record(int requested, int team, double particle_steps, double seconds);
  // While measuring (the start, a probe): the particle-steps of the next
  // segment (0: one step, no rate known yet); otherwise the work of the
  // seconds until the next probe (>= measure_s) at the reference's rate;
  // infinity for a request of one thread.
  double piece_work(int requested) const;

  long probes() const { return probes_; }      // probes of the other size started
  long switches() const { return switches_; }  // times the chosen size changed
  const TeamPolicySettings& settings() const { return settings_; }

 private:
  struct Measurement {
    double work = 0;  // particle-steps
    double seconds = 0;
  };
  int other() const { return chosen_ == 1 ? requested_ : 1; }
  void start(int requested);
  void decide();
  Measurement reference_total() const;

  TeamPolicySettings settings_;
  int requested_ = 0;  // 0: nothing recorded yet
  int chosen_ = 1;
  bool probing_ = false;
  std::deque<Measurement> reference_;  // the latest segments on the chosen team, >= measure_s together
  Measurement probe_;
  double until_probe_s_ = 0;  // seconds on the chosen team before the next probe
  double probe_after_s_ = 0;  // the current interval between probes
  long probes_ = 0;
  long switches_ = 0;
};

}  // namespace greenbody::dem
