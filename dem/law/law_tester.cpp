#include "dem/law/law_tester.h"

#include <stdexcept>

namespace greenbody::dem {

std::vector<LawTestRecord> run_law_test(const ContactLaw& law, const ContactPair& pair, const LoadProgram& prog) {
  const std::size_t n = prog.approach.size();
  if (n < 2) throw std::invalid_argument("law test: the program needs at least two waypoints");
  if (prog.tangential_displacement.size() != n)
    throw std::invalid_argument("law test: approach and tangential displacement need the same number of waypoints");
  if (prog.steps_per_segment < 1 || !(prog.step_time > 0))
    throw std::invalid_argument("law test: steps_per_segment >= 1 and step_time > 0 required");

  ContactHistory history;
  std::vector<LawTestRecord> records;
  records.reserve((n - 1) * prog.steps_per_segment + 1);
  double u_previous = prog.tangential_displacement.front();
  double h_previous = prog.approach.front();
  const auto record = [&](int step, double h, double u) {
    ContactKinematics kin;
    kin.approach = h;
    kin.approach_rate = (h - h_previous) / prog.step_time;
    kin.normal = Vec3::UnitZ();
    kin.tangential_increment = Vec3(u - u_previous, 0, 0);
    kin.tangential_velocity = kin.tangential_increment / prog.step_time;
    LawTestRecord r;
    r.step = step;
    r.time = step * prog.step_time;
    r.approach = h;
    r.tangential_displacement = u;
    r.response = law.evaluate(pair, kin, history);
    r.h_max = history.h_max;
    r.residual_approach = history.unloading.residual_approach;
    r.bond = history.bond;
    records.push_back(r);
    h_previous = h;
    u_previous = u;
  };
  record(0, prog.approach.front(), prog.tangential_displacement.front());
  int step = 0;
  for (std::size_t s = 0; s + 1 < n; ++s) {
    for (int k = 1; k <= prog.steps_per_segment; ++k) {
      const double f = static_cast<double>(k) / prog.steps_per_segment;
      record(++step, prog.approach[s] + f * (prog.approach[s + 1] - prog.approach[s]),
             prog.tangential_displacement[s] + f * (prog.tangential_displacement[s + 1] - prog.tangential_displacement[s]));
    }
  }
  return records;
}

double work_done(const std::vector<LawTestRecord>& r) {
  double work = 0;
  for (std::size_t i = 1; i < r.size(); ++i) {
    const double dh = r[i].approach - r[i - 1].approach;
    const double du = r[i].tangential_displacement - r[i - 1].tangential_displacement;
    // The tangential force acts on body 1 against its displacement: work on the contact is -F_T du.
    work += 0.5 * (r[i].response.normal_force + r[i - 1].response.normal_force) * dh -
            0.5 * (r[i].response.tangential_force.x() + r[i - 1].response.tangential_force.x()) * du;
  }
  return work;
}

const char* branch_name(Branch b) {
  switch (b) {
    case Branch::separated: return "separated";
    case Branch::loading: return "loading";
    case Branch::unloading: return "unloading";
    case Branch::tension: return "tension";
  }
  return "?";
}

const char* bond_name(BondState b) {
  switch (b) {
    case BondState::none: return "none";
    case BondState::intact: return "intact";
    case BondState::broken: return "broken";
  }
  return "?";
}

}  // namespace greenbody::dem
