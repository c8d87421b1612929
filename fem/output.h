#pragma once
// fem output files. Every file is written atomically (common/atomic_file.h:
// a temporary name in the same directory, then renamed over the final name).
#include <string>
#include <vector>

#include "fem/parameters.h"
#include "fem/solver.h"

namespace greenbody::fem {

// The shift vector of the MappingQEulerian that writes the VTU: u plus, at
// every support point of the Q2 element, the offset from its bilinear (Q1)
// position to its position under `mapping` (the solver's curved MappingQ), so
// the VTU points are X + u on the curved geometry (edge midpoints on the arc,
// not on its chords). Zero offset at the vertices.
dealii::Vector<double> vtu_point_displacement(const dealii::Mapping<2>& mapping, const dealii::DoFHandler<2>& dof,
                                              const dealii::Vector<double>& u);

// curve.csv: h_m,F_N,a_m,phase,plastic_dissipation_J,bonded_radius_m (0 without a bond)
void write_curve_csv(const std::string& path, const std::vector<CurvePoint>& curve);
// granule_stress.csv: one row per recorded step (the rows of curve.csv), the
// fracture quantities of fem/granule_stress.h.
void write_granule_stress_csv(const std::string& path, const std::vector<GranuleStress>& rows);
// summary.json; with `stress` (the recorded steps) also the fracture
// quantities at the largest force and the largest principal stress of the run.
void write_summary_json(const std::string& path, const Parameters& p, const RunSummary& s,
                        const std::vector<GranuleStress>& stress = {});

}  // namespace greenbody::fem
