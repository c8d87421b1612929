// Test helper of cli.calibrate_fem: copies a contact_law.h5 with the forces of
// one FE run's branch scaled, so that `greenbody-calibrate check` on the copy
// must fail on exactly that run and branch (a law that drifted from its FE
// curves, or curves edited after the fit).
//
//   doctor_law_file IN.h5 OUT.h5 BRANCH FACTOR [ROLE]
//
// BRANCH is load, unload, reload, tension or pull_off (the tension samples:
// the FE pull-off force scales with them), or tangential_stiffness (the FE
// contact radius a_m of every sample scales instead); the run doctored is the deepest
// one with samples on that branch (among the runs of ROLE, fit or held_out,
// when given), and its name is printed on stdout.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "calibrate/law_check.h"
#include "common/law_file.h"

int main(int argc, char** argv) {
  using namespace greenbody;
  if (argc != 5 && argc != 6) {
    std::fprintf(stderr, "usage: doctor_law_file IN.h5 OUT.h5 BRANCH FACTOR [ROLE]\n");
    return 2;
  }
  try {
    io::LawFile law = io::read_law_file(argv[1]);
    const std::string branch = argv[3];
    const double factor = std::strtod(argv[4], nullptr);
    int phase = -1;
    for (std::size_t b = 0; b < calibrate::law_branches().size(); ++b)
      if (calibrate::law_branches()[b] == branch) phase = static_cast<int>(b);
    const bool radius = branch == calibrate::tangential_stiffness_branch;
    if (branch == calibrate::pull_off_branch) phase = static_cast<int>(io::FePhase::tension);
    if (radius) phase = static_cast<int>(io::FePhase::load);
    if (phase < 0) throw std::runtime_error("unknown branch '" + branch + "'");
    io::FeRun* target = nullptr;
    std::string name;
    const std::string role = argc == 6 ? argv[5] : "";
    for (auto& [n, run] : law.fe_runs)
      for (const int p : run.phase)
        if ((role.empty() || run.role == role) && p == phase && (!target || run.h_max_over_R > target->h_max_over_R))
          target = &run, name = n;
    if (!target) throw std::runtime_error("no FE run" + (role.empty() ? "" : " of role " + role) +
                                          " has samples on branch '" + branch + "'");
    for (std::size_t i = 0; i < target->F_N.size(); ++i)
      if (radius) target->a_m[i] *= factor;
      else if (target->phase[i] == phase) target->F_N[i] *= factor;
    io::write_law_file(argv[2], law);
    std::printf("%s\n", name.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "doctor_law_file: %s\n", e.what());
    return 1;
  }
}
