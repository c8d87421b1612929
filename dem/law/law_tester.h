#pragma once
// The law tester (after YADE's LawTester): drives one contact through a
// prescribed history of approach h and tangential displacement u_t and
// records the law's response step by step. It is the bridge between FE
// curves and the DEM law: calibrate compares FE runs with it, the DEM's
// engine must give the same numbers for the same history.
#include <vector>

#include "dem/law/contact_law.h"

namespace greenbody::dem {

// Piecewise-linear program through waypoints; each segment is cut into
// steps_per_segment equal steps of duration step_time (the rates feed the damping).
struct LoadProgram {
  std::vector<double> approach;                // h at the waypoints [m]
  std::vector<double> tangential_displacement; // u_t at the waypoints [m] (along x)
  int steps_per_segment = 200;
  double step_time = 1e-6;                     // [s]
};

struct LawTestRecord {
  int step = 0;
  double time = 0;
  double approach = 0;
  double tangential_displacement = 0;
  ContactResponse response;
  double h_max = 0;
  double residual_approach = 0;
  BondState bond = BondState::none;
};

std::vector<LawTestRecord> run_law_test(const ContactLaw& law, const ContactPair& pair, const LoadProgram& program);

// Work done on the contact along the records (trapezoidal rule over the normal
// and tangential paths) [J]; for a closed cycle this is the dissipated energy.
double work_done(const std::vector<LawTestRecord>& records);

const char* branch_name(Branch b);
const char* bond_name(BondState b);

}  // namespace greenbody::dem
