#include "dem/engine/team_policy.h"

#include <algorithm>
#include <limits>

namespace greenbody::dem {

int TeamPolicy::team(int requested) const {
  if (requested <= 1 || requested != requested_) return requested;  // nothing to choose, or a new request
  return probing_ ? other() : chosen_;
}

void TeamPolicy::start(int requested) {
  requested_ = requested;
  chosen_ = requested;
  probing_ = false;
  reference_.clear();
  probe_ = Measurement{};
  until_probe_s_ = 0;  // probe as soon as there is a reference
  probe_after_s_ = 0;  // the first confirming probe sets probe_after_s
}

TeamPolicy::Measurement TeamPolicy::reference_total() const {
  Measurement total;
  for (const Measurement& m : reference_) {
    total.work += m.work;
    total.seconds += m.seconds;
  }
  return total;
}

double TeamPolicy::piece_work(int requested) const {
  if (requested <= 1) return std::numeric_limits<double>::infinity();
  const bool fresh = requested != requested_;
  const Measurement ref = fresh ? Measurement{} : reference_total();
  if (!fresh && !probing_ && ref.seconds >= settings_.measure_s) {
    // Measured: run up to the next probe (at least measure_s, so that the
    // segment stays the reference; the engine's team forks once per segment).
    return std::max(until_probe_s_, settings_.measure_s) * ref.work / ref.seconds;
  }
  // The rate of the size being measured: the probe's so far, else the reference's.
  const Measurement& seen = probing_ && !fresh ? probe_ : ref;
  if (!(seen.seconds > 0) || !(seen.work > 0)) return 0;
  return 0.25 * settings_.measure_s * seen.work / seen.seconds;
}

void TeamPolicy::record(int requested, int team, double particle_steps, double seconds) {
  if (requested != requested_) start(requested);
  if (requested <= 1 || team != this->team(requested)) return;
  if (probing_) {
    probe_.work += particle_steps;
    probe_.seconds += seconds;
    if (probe_.seconds >= settings_.measure_s) decide();
    return;
  }
  // The reference: the latest segments on the chosen team, the oldest
  // dropped while the rest still spans measure_s (the cost per step changes
  // along a run: compare with what came just before the probe).
  reference_.push_back({particle_steps, seconds});
  double spanned = reference_total().seconds;
  while (reference_.size() > 1 && spanned - reference_.front().seconds >= settings_.measure_s) {
    spanned -= reference_.front().seconds;
    reference_.pop_front();
  }
  until_probe_s_ -= seconds;
  if (until_probe_s_ <= 0 && spanned >= settings_.measure_s) {
    probing_ = true;
    probe_ = Measurement{};
    ++probes_;
  }
}

void TeamPolicy::decide() {
  probing_ = false;
  const Measurement ref = reference_total();
  // Seconds per particle-step of each size; no work measured counts as no evidence.
  const bool faster = probe_.work > 0 && ref.work > 0 &&
                      probe_.seconds / probe_.work < (1 - settings_.switch_margin) * (ref.seconds / ref.work);
  if (faster) {
    chosen_ = other();
    ++switches_;
    reference_.assign(1, probe_);  // the probe is the new size's reference
    probe_after_s_ = settings_.probe_after_s;
  } else {
    const double base = settings_.probe_after_s;
    probe_after_s_ = std::clamp(2 * probe_after_s_, base, std::max(base, settings_.longest_probe_after_s));
  }
  until_probe_s_ = probe_after_s_;
}

}  // namespace greenbody::dem
