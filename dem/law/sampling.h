#pragma once
// Sampling a normal model onto the tables of contact_law.h5: how an analytic
// preset becomes a tabulated law, and how calibrate turns a fitted law into the
// file the DEM reads.
#include "common/law_file.h"
#include "dem/law/contact_law.h"

namespace greenbody::dem {

struct TableGrid {
  double h_over_R_min = 1e-4;
  double h_over_R_max = 1.0;
  // Log-log linear interpolation is exact on power-law stretches; its error
  // sits at the kinks of a piecewise law: a log-slope jump J inside a segment
  // of width ln(10)/p costs up to J ln(10)/(4 p) for p points per decade, so
  // 4000 per decade keeps the presets' kinks (J <= 0.5) at <= 7.2e-5.
  int points_per_decade = 4000;
  std::vector<double> nodes() const;
};

// Samples the law for an equal pair of granule radius R (R_ref = R, R* = R/2).
// sigma_ref: the force scale of the dimensionless columns (> 0).
io::LawTables sample_tables(const ContactLaw& law, double granule_radius, double reference_stress,
                            const TableGrid& grid = {});

// The natural force scale of a family: sigma_y for the elastic–plastic preset,
// E* for Hertz, the stored one for a table.
double natural_reference_stress(const ContactLaw& law);

}  // namespace greenbody::dem
