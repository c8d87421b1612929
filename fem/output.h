#pragma once
// fem output files. Every file is written atomically: to "<name>.tmp.<pid>"
// in the same directory, then renamed over the final name.
#include <string>
#include <vector>

#include "fem/parameters.h"
#include "fem/solver.h"

namespace greenbody::fem {

void write_file_atomically(const std::string& path, const std::string& content);
// curve.csv: h_m,F_N,a_m,phase,plastic_dissipation_J
void write_curve_csv(const std::string& path, const std::vector<CurvePoint>& curve);
void write_summary_json(const std::string& path, const Parameters& p, const RunSummary& s);

}  // namespace greenbody::fem
